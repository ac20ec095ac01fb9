// import_data (Table II): a teammate's exported data in this robot's frame; see reframe_action.hpp.
#include "../common/reframe_action.hpp"

COMUTAR_PLUGIN("import_data", registrar) {
  registrar.add_action<comutar::plugins::ReframeAction<comutar::plugins::Reframe::kImport>>();
}
