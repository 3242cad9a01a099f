// Must NOT compile (ctest contact_law_bad_kernel_refused, tests/scripts.cmake): a contact law over
// a kernel without slip_limit. The test passes when the compiler's message names the unsatisfied
// concept (ContactKernel) and the missing member, i.e. a wrong kernel fails with one message at
// ContactLaw<K>, not deep inside the pass.
#include "contact_kernel_probes.hpp"
#include "plugin/contact_law.hpp"

namespace clump2d {
using BadLaw = ContactLaw<probe::WithoutSlipLimit>;
BadLaw* make_bad_law(ParamValues p) { return new BadLaw(std::move(p)); }
}  // namespace clump2d
