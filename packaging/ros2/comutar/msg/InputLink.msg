# What feeds one input of an action: "<robot>/<instance>/<port>" of its producer, on this
# robot or another (a coalition's export feeding this import).

string port
string source
