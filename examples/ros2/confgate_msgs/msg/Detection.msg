# A detection of the UGV in one UAV camera frame (topic <ns>/detections).
std_msgs/Header header     # stamp = capture time
string stream_id           # vehicle / camera stream
uint64 sequence_number     # +1 per frame of the stream
float64 cx                 # box centre x / image width
float64 cy                 # box centre y / image height
float64 area               # box area / image area
float64 aspect_ratio       # box height / width
float64 score              # detector confidence, NaN if unknown
uint32 image_width
uint32 image_height
bool has_prediction        # prediction holds the UAV's heading; false (the default): the gate predicts
float64 prediction         # heading predicted on the UAV [deg]; read only with has_prediction
float64 ground_truth       # simulator ground truth [deg], NaN in the field
bool has_oriented_box     # the detector gave an oriented box; false (the default): axis-aligned only
float64 box_angle          # its long axis [deg], image axes (x right, y down), in [-90, 90)
float64 box_elongation     # its long side / short side (>= 1)
