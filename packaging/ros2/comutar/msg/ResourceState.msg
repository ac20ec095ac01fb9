string name
string kind
float64 capacity  # NaN unless the kind is scalar
bool travels  # `load` holds the value; false for a plugin-defined kind
DemandValue load  # holder empty
string text  # the load as its kind describes it
DemandValue[] holds  # each demand reserved on it, by holder
