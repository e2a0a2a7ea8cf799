<library path="confgate_dnn_detector">
  <class name="confgate/DnnDetector" type="confgate::sources::DnnDetector"
         base_class_type="confgate::sdk::DetectionSource">
    <description>Boxes the UGV in a video file or image folder with the user's own ONNX detector through OpenCV DNN: YOLOv5, YOLOv8 and YOLOv8-OBB outputs, letterboxing, score threshold, class filter, NMS, the best box of the class (or the one nearest the previous).</description>
  </class>
</library>
