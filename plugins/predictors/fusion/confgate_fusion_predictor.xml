<library path="confgate_fusion_predictor">
  <class name="confgate/FusionHeadingPredictor" type="confgate::predictors::FusionHeadingPredictor"
         base_class_type="confgate::sdk::HeadingPredictor">
    <description>Fuses the track's motion heading, the oriented box's heading and the paper's ANN on the circle (wrap-safe), weighting each by its sigma; unknown when no source knows.</description>
  </class>
</library>
