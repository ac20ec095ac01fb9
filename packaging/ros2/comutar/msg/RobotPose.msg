builtin_interfaces/Time stamp
string frame_id
string robot_id
float64 x
float64 y
float64 theta
# Row-major 3x3 covariance of (x, y, theta).
float64[9] covariance
