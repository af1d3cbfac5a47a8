#include "stages/all_stages.hpp"

#include "stages/check/stage/check_stages.hpp"
#include "stages/export/export_stages.hpp"
#include "stages/filtering/filtering_stages.hpp"
#include "stages/localization/stage/localization_stages.hpp"
#include "stages/mapping/mapping_stages.hpp"
#include "stages/multimap/stage/multimap_stages.hpp"
#include "stages/profiles/profiles_stages.hpp"
#include "stages/registration/registration_stages.hpp"

namespace cellmap {

void registerAllStages(Registry& registry) {
  registerProfilesStages(registry);
  registerFilteringStages(registry);
  registerMappingStages(registry);
  registerExportStages(registry);
  registerMultimapStages(registry);
  registerLocalizationStages(registry);
  registerRegistrationStages(registry);
  registerCheckStages(registry);
}

}  // namespace cellmap
