// Explicit instantiations of the envelope templates (declared extern in the headers).
#include "hrmplan/envelope/corner_envelope.hpp"

namespace hrmplan {
template class CornerEnvelope<double>;
template class CornerEnvelope<float>;
}  // namespace hrmplan
