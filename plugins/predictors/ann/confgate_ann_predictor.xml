<library path="confgate_ann_predictor">
  <class name="confgate/AnnPredictor" type="confgate::predictors::AnnPredictor"
         base_class_type="confgate::sdk::HeadingPredictor">
    <description>The paper's lightweight feed-forward ANN on [cx, cy, area, aspect_ratio], trained by `confgate train` with cv::ml::ANN_MLP and loaded from its cv::FileStorage model file.</description>
  </class>
</library>
