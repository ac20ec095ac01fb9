string name
string kind
float64 capacity  # NaN when the kind has no numeric capacity (position)
