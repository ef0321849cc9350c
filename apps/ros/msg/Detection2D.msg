# One object detection in an image: the fields of a detector's box as
# objslam's core takes it (hal::Detection; detections.csv has the same
# columns). docs/ROS.md maps it field for field to vision_msgs/Detection2D.
string label      # class name, looked up in the priors table (e.g. "chair")
float64 score     # confidence, in [0, 1]
float64 x_min     # the box in pixels of the image the detections are for
float64 y_min
float64 x_max
float64 y_max
int32 instance    # ground-truth identity (oracle association only); -1 when unknown
