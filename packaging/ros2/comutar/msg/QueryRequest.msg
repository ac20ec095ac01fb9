# A query σ in the paper's notation, broadcast on rt/comutar/queries.

string query_id  # unique per consumer: "<robot>/<n>"
string consumer  # robot id
string query  # e.g. "OBSTACLES,ANY,[0:-1s],[0:1,0:1],15Hz,1cm,20s"
float64 deadline  # seconds after `stamp` by which answers count
builtin_interfaces/Time stamp
