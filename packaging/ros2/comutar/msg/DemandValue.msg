# A constraint function's value, carried to the robot that owns the resource: a scalar
# amount, or a position region (inside `stay_in` = [x0, x1, y0, y1] when it is given, and
# outside each keep-out disc, `keep_out` = x, y, radius, ...).

string holder  # "<robot>/<action instance>" that demands it
string resource
string kind  # the resource kind's name
bool scalar  # `amount` holds the value, else the region fields do
float64 amount
bool nowhere  # the empty region
float64[] stay_in
float64[] keep_out
