<library path="confgate_onnx_predictor">
  <class name="confgate/OnnxPredictor" type="confgate::predictors::OnnxPredictor"
         base_class_type="confgate::sdk::HeadingPredictor">
    <description>Any ONNX regressor with 4 inputs [cx, cy, area, aspect_ratio] and 1 output (heading in degrees), run with OpenCV DNN.</description>
  </class>
</library>
