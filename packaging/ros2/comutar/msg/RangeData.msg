builtin_interfaces/Time stamp
string frame_id
# The sensor's pose in frame_id when the scan was taken.
float64 origin_x
float64 origin_y
float64 origin_theta
float32 angle_min
float32 angle_increment
float32 range_min
float32 range_max
float32[] ranges
