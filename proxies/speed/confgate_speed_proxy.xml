<library path="confgate_speed_proxy">
  <class name="confgate/SpeedProxy" type="confgate::proxies::SpeedProxy"
         base_class_type="confgate::sdk::ReliabilityProxy">
    <description>Passes when the track's ground speed (box centre through an image-to-ground homography, over a window of frames) is at least min_speed: fast enough for motion to carry a heading.</description>
  </class>
</library>
