<library path="confgate_video_detector">
  <class name="confgate/VideoDetector" type="confgate::sources::VideoDetector"
         base_class_type="confgate::sdk::DetectionSource">
    <description>Detects the UGV in real footage: a video file, an image folder or a printf-style image pattern, read with cv::VideoCapture / cv::imread, boxed by colour threshold or background subtraction.</description>
  </class>
</library>
