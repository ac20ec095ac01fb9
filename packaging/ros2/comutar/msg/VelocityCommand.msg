builtin_interfaces/Time stamp
string robot_id
float64 linear  # m/s along the robot's heading
float64 angular  # rad/s, counter-clockwise
