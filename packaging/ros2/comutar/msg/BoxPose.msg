builtin_interfaces/Time stamp
string frame_id
string box_id
float64 x
float64 y
float64 theta
float64 length
float64 width
