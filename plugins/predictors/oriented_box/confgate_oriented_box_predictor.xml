<library path="confgate_oriented_box_predictor">
  <class name="confgate/OrientedBoxPredictor" type="confgate::predictors::OrientedBoxPredictor"
         base_class_type="confgate::sdk::HeadingPredictor">
    <description>Heading from the oriented box's long axis; its 180-degree ambiguity resolved by the track's motion, or by continuity while standing; unknown until resolved; sigma grows as the box becomes square.</description>
  </class>
</library>
