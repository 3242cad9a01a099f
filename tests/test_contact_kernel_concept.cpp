// The ContactKernel concept (plugin/contact_kernel.hpp) accepts the five laws' kernels and a
// complete probe kernel, and refuses a kernel that misses any single requirement: the checks are
// static_asserts, so this file does not compile if the concept is too lax (or too strict for a real
// law). That ContactLaw<K> refuses such a kernel with the concept's message is the ctest
// contact_law_bad_kernel_refused (tests/compile_fail/contact_law_bad_kernel.cpp).
#include <gtest/gtest.h>

#include <type_traits>

#include "contact_kernel_probes.hpp"
#include "plugin/contact_kernel.hpp"
#include "plugin/hertz_mindlin.hpp"
#include "plugin/liggghts_hertz.hpp"
#include "plugin/liggghts_hooke_stiffness.hpp"
#include "plugin/linear_spring.hpp"
#include "plugin/yade_cundall_strack.hpp"

namespace clump2d {
namespace {

static_assert(ContactKernel<LinearSpringKernel>);
static_assert(ContactKernelVariant<LinearSpringKernel, std::true_type>);  // its cohesive pass
static_assert(ContactKernel<YadeCundallStrackKernel>);
static_assert(ContactKernel<HertzMindlinKernel>);
static_assert(ContactKernel<LiggghtsHookeStiffnessKernel>);
static_assert(ContactKernel<LiggghtsHertzKernel>);

static_assert(ContactKernel<probe::Complete>);
static_assert(!ContactKernel<probe::WithoutSlipLimit>);
static_assert(!ContactKernel<probe::PairReturnsVec2>);
static_assert(!ContactKernel<probe::WithoutWall>);
static_assert(!ContactKernel<probe::KernelParts>);
// Its plain variant is fine; the cohesive one its dispatch passes is not (ContactLaw::step's
// static_assert names it).
static_assert(ContactKernel<probe::CohesiveVariantUnhandled>);
static_assert(!ContactKernelVariant<probe::CohesiveVariantUnhandled, std::true_type>);

TEST(ContactKernelConcept, TheChecksAreCompileTime) { SUCCEED() << "static_asserts above"; }

}  // namespace
}  // namespace clump2d
