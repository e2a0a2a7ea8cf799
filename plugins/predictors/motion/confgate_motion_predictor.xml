<library path="confgate_motion_predictor">
  <class name="confgate/MotionHeadingPredictor" type="confgate::predictors::MotionHeadingPredictor"
         base_class_type="confgate::sdk::HeadingPredictor">
    <description>Heading from the track's motion: a constant-velocity Kalman filter on the box centre (through an image-to-ground homography), the heading and its sigma from the filtered velocity; no heading below min_speed.</description>
  </class>
</library>
