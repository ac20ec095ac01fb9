// export_data (Table II): this robot's data in the shared map frame; see reframe_action.hpp.
#include "../common/reframe_action.hpp"

COMUTAR_PLUGIN("export_data", registrar) {
  registrar.add_action<comutar::plugins::ReframeAction<comutar::plugins::Reframe::kExport>>();
}
