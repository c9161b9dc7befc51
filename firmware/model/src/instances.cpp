// SPDX-License-Identifier: MIT
// The model kernels instantiated under the firmware flags (see firmware/CMakeLists.txt).
#include "exo/model/dynamics.hpp"
#include "exo/model/exo_model.hpp"

namespace exo::model {

template ExoChain<float> MakeExoChain<float>(const ExoGeometry&, const ExoMassBudget&);
template ExoChain<double> MakeExoChain<double>(const ExoGeometry&, const ExoMassBudget&);
template ModelTerms<float, 5> EvaluateModel<float, 5>(const Chain<float, 5>&,
                                                      const VectorN<float, 5>&,
                                                      const VectorN<float, 5>&);
template ModelTerms<double, 5> EvaluateModel<double, 5>(const Chain<double, 5>&,
                                                        const VectorN<double, 5>&,
                                                        const VectorN<double, 5>&);
template VectorN<float, 5> InverseDynamics<float, 5>(const Chain<float, 5>&,
                                                     const Kinematics<float, 5>&,
                                                     const VectorN<float, 5>&,
                                                     const VectorN<float, 5>&, bool);
template Chain<float, 5> ScaleChain<float, 5>(const Chain<float, 5>&, const ChainScaling&);

}  // namespace exo::model
