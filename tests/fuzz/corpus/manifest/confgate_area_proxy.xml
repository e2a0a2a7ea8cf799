<library path="confgate_area_proxy">
  <class name="confgate/AreaProxy" type="confgate::proxies::AreaProxy"
         base_class_type="confgate::sdk::ReliabilityProxy">
    <description>Visibility proxy: passes when the normalised bounding-box area is at least tau_area.</description>
  </class>
</library>
