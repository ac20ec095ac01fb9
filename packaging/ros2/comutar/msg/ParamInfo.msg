# A parameter a task may set on an action that accomplishes it.

string name
string type  # boolean, integer, number, string
float64 min  # NaN: unbounded
float64 max
