// Compile-time checks of the shipped payloads: instantiating PayloadTraits
// runs every static_assert (trivially copyable, standard layout, ids...).
#include "softgrasp/ipc/payloads.hpp"

#include "softgrasp/ipc/payload_traits.hpp"

namespace softgrasp::ipc {

template struct PayloadTraits<KeyPointObservation>;
template struct PayloadTraits<PointCloud>;
template struct PayloadTraits<ArmState>;
template struct PayloadTraits<GripperCommand>;

}  // namespace softgrasp::ipc
