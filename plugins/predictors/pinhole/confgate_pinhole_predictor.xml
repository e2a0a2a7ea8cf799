<library path="confgate_pinhole_predictor">
  <class name="confgate/PinholePredictor" type="confgate::predictors::PinholePredictor"
         base_class_type="confgate::sdk::HeadingPredictor">
    <description>Training-free baseline: the world bearing of the camera ray through the box centre, from the camera intrinsics, yaw and pitch.</description>
  </class>
</library>
