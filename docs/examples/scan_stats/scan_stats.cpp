// The plugin's one registration block; the action itself is in scan_stats.hpp.
#include "scan_stats.hpp"

COMUTAR_PLUGIN("scan_stats", registrar) { registrar.add_action<scan_stats::ScanStats>(); }
