# The detections of one image. header.stamp is the image's header.stamp (the
# node pairs them by it, nearest within 0.02 s); header.frame_id its frame.
Header header
Detection2D[] detections
