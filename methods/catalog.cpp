/// \file
/// The one explicit list of built-in methods (ARCHITECTURE.md "Plug-ins"), in the order of
/// Donner2018's comparison followed by the others.

#include "framework/catalog.hpp"

#include "methods/beam2d/beam2d.hpp"
#include "methods/erhart_hirche/erhart_hirche.hpp"
#include "methods/external/external_method.hpp"
#include "methods/one_dimensional/groten_1d.hpp"
#include "methods/optimization/opt_method.hpp"
#include "methods/point_mass/point_mass.hpp"
#include "methods/pseudoinverse/gm_plus.hpp"
#include "methods/pseudoinverse/inertia_weighted.hpp"
#include "methods/pseudoinverse/nonsqueezing.hpp"
#include "methods/pseudoinverse/pinv.hpp"
#include "methods/schmidts/schmidts.hpp"
#include "methods/virtual_linkage/virtual_linkage.hpp"

namespace wb {

const MethodCatalog& BuiltinMethods() {
  static const MethodCatalog catalog = [] {
    MethodCatalog c;
    c.push_back(MakeMethodEntry<PointMassMethod>());
    c.push_back(MakeMethodEntry<PinvMethod>());
    c.push_back(MakeMethodEntry<NonsqueezingMethod>());
    c.push_back(MakeMethodEntry<VirtualLinkageMethod>());
    c.push_back(MakeMethodEntry<GmPlusMethod>());
    c.push_back(MakeMethodEntry<InertiaWeightedMethod>());
    c.push_back(MakeMethodEntry<OptMethod>());
    c.push_back(MakeMethodEntry<ErhartHircheMethod>());
    c.push_back(MakeMethodEntry<Beam2dMethod>());
    c.push_back(MakeMethodEntry<SchmidtsMethod>());
    c.push_back(MakeMethodEntry<Groten1dMethod>());
    c.push_back(ExternalMethodEntry());
    return c;
  }();
  return catalog;
}

}  // namespace wb
