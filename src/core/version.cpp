#include "hrmplan/core/version.hpp"

namespace hrmplan {

const char* version() { return HRMPLAN_VERSION_STRING; }

}  // namespace hrmplan
