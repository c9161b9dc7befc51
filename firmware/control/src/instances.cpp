// SPDX-License-Identifier: MIT
// Explicit instantiations of the control kernels under the firmware flags (no exceptions, no RTTI,
// EIGEN_NO_MALLOC): a kernel that needs any of them fails this translation unit on every preset.
#include "exo/control/adaptive_gain.hpp"
#include "exo/control/controller_instances.hpp"
#include "exo/control/it2_fis.hpp"
#include "exo/control/oustaloup.hpp"
#include "exo/control/oustaloup_parallel.hpp"
#include "exo/core/fixed.hpp"

namespace exo::control {

template class FractionalOperator<float, 21>;
template class FractionalOperator<double, 21>;
template class FractionalOperator<float, 10>;
template class FractionalOperator<double, 10>;
template class FractionalOperator<Q20, 21>;
template class ParallelFractionalOperator<float, 21>;
template class ParallelFractionalOperator<double, 21>;
template class ParallelFractionalOperator<float, 10>;
template class ParallelFractionalOperator<Q20, 21>;
template OustaloupCheck DecomposeOustaloup<21>(const OustaloupSpec&, ParallelOustaloup<21>*);
template OustaloupCheck DesignOustaloup<21>(const OustaloupSpec&, OustaloupDesign<21>*);

template class CentreOfSets<float, 5>;
template class CentreOfSets<double, 5>;
template class It2Fis<float, 1, 5, 5>;
template class It2Fis<double, 1, 5, 5>;
template class AdaptiveGain<float, 5>;
template class AdaptiveGain<double, 5>;
template class CentreOfSets<Q20, 5>;
template class It2Fis<Q20, 1, 5, 5>;
template class AdaptiveGain<Q20, 5>;

template class Controller<float, 5>;
template class Controller<double, 5>;
template class Controller<float, 5, 10>;
template class Controller<Q20, 5>;

}  // namespace exo::control
