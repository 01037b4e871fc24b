// The tables of names: the option table covers every option and is what validate() checks, the
// kernel and failure-criterion tables are what the name look-ups use.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <iterator>
#include <set>
#include <string>

#include "sphimpact/fracture/FailureCriteria.h"
#include "sphimpact/kernels/Kernels.h"
#include "sphimpact/solver/Options.h"

using namespace sphimpact;

namespace {

const OptionInfo& row(const std::string& name) {
  for (const OptionInfo& o : option_table())
    if (name == o.name) return o;
  throw std::invalid_argument("no option " + name);
}

// The message validate() gives for o, or "" if it accepts it.
std::string refusal(const SolverOptions& o) {
  try {
    o.validate();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(OptionTable, NamesAreUniqueAndEveryRowReachesItsMember) {
  std::set<std::string> names;
  for (const OptionInfo& o : option_table()) {
    EXPECT_TRUE(names.insert(o.name).second) << o.name;
    EXPECT_GT(std::strlen(o.doc), 0u) << o.name;
    switch (o.type) {
      case OptionInfo::Type::Real: EXPECT_NE(o.real, nullptr) << o.name; break;
      case OptionInfo::Type::Integer: EXPECT_NE(o.integer, nullptr) << o.name; break;
      case OptionInfo::Type::Flag: EXPECT_NE(o.flag, nullptr) << o.name; break;
      case OptionInfo::Type::Choice: EXPECT_FALSE(o.choices.empty()) << o.name; break;
    }
  }
}

TEST(OptionTable, DefaultsLieWithinTheirRanges) {
  SolverOptions o;
  o.spacing = 0.01;  // the one option without a default
  EXPECT_EQ(refusal(o), "");
  for (const OptionInfo& r : option_table())
    if (r.type == OptionInfo::Type::Choice) {
      EXPECT_NO_THROW(r.choice(o)) << r.name;
    }
}

TEST(OptionTable, EveryRangeIsCheckedAtBothEndsWithAOneLineMessage) {
  // Just outside each bound (or the bound itself where it is open) is refused, naming the option,
  // the value and the range; the bound itself, where it is closed, is accepted.
  for (const OptionInfo& r : option_table()) {
    if (r.type != OptionInfo::Type::Real && r.type != OptionInfo::Type::Integer) continue;
    auto with = [&](double v) {
      SolverOptions o;
      o.spacing = 0.01;
      if (r.real) o.*(r.real) = v;
      else o.*(r.integer) = static_cast<int>(v);
      return o;
    };
    const double step = r.type == OptionInfo::Type::Integer ? 1.0 : 1e-9 * std::max(1.0, std::fabs(r.low));
    if (r.bounded_below()) {
      const double bad = r.low_open ? r.low : r.low - step;
      const std::string m = refusal(with(bad));
      EXPECT_NE(m.find(std::string(r.name) + " must be " + r.describe()), std::string::npos) << r.name << ": " << m;
      EXPECT_NE(m.find("got " + OptionInfo::format(bad)), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos);
      if (!r.low_open) {
        EXPECT_EQ(refusal(with(r.low)), "") << r.name;
      }
    }
    if (r.bounded_above()) {
      const double bad = r.high_open ? r.high : r.high + (r.integer ? 1.0 : 1e-9 * std::max(1.0, r.high));
      EXPECT_NE(refusal(with(bad)).find(std::string(r.name) + " must be "), std::string::npos) << r.name;
    }
    EXPECT_NE(refusal(with(std::nan(""))), "") << r.name;
  }
  EXPECT_EQ(row("h_factor").describe(), "in [0.8, 3]");
  EXPECT_EQ(row("spacing").describe(), "a finite value > 0 m");
  EXPECT_EQ(row("cfl").describe(), "in (0, 1]");
}

TEST(OptionTable, ChoicesFollowTheirEnumsAndRefuseOtherNames) {
  SolverOptions o;
  const OptionInfo& f = row("formulation");
  EXPECT_EQ(f.choice(o), "total");  // the default
  f.set_choice(o, "updated");
  EXPECT_EQ(o.formulation, Formulation::UpdatedLagrangian);
  row("plane").set_choice(o, "stress");
  EXPECT_EQ(o.plane, PlaneKind::Stress);
  row("geometry").set_choice(o, "axisymmetric");
  EXPECT_TRUE(o.axisymmetric());
  try {
    row("geometry").set_choice(o, "spherical");
    FAIL() << "an unknown geometry was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "geometry must be one of planar, axisymmetric, got 'spherical'");
  }
  // The kernel option's choices are the kernel table's names, in KernelKind order.
  const OptionInfo& k = row("kernel");
  ASSERT_EQ(k.choices.size(), std::size(kernel_table));
  for (std::size_t i = 0; i < k.choices.size(); ++i) {
    k.set_choice(o, k.choices[i]);
    EXPECT_EQ(o.kernel, kernel_table[i].kind);
    EXPECT_STREQ(kernel_name(o.kernel), kernel_table[i].name);
  }
}

TEST(KernelTable, EachRowDispatchesToItsOwnKernel) {
  // A row whose kind with_kernel does not handle would fall through to another kernel: each row's
  // kernel must differ from every other's at some r, and its support be the table's.
  for (const KernelInfo& a : kernel_table) {
    EXPECT_EQ(kernel_kind_from_name(a.name), a.kind);
    EXPECT_DOUBLE_EQ(with_kernel<2>(a.kind, [](auto k) { return k.support(); }), a.support) << a.name;
    for (const KernelInfo& b : kernel_table) {
      if (a.kind == b.kind) continue;
      double differ = 0.0;
      for (double r : {0.3, 0.9, 1.5, 2.5})
        differ += std::fabs(with_kernel<2>(a.kind, [r](auto k) { return k.W(r, 1.0); }) -
                            with_kernel<2>(b.kind, [r](auto k) { return k.W(r, 1.0); }));
      EXPECT_GT(differ, 1e-6) << a.name << " and " << b.name;
    }
  }
  try {
    kernel_kind_from_name("gaussian");
    FAIL() << "an unknown kernel was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "kernel: unknown name 'gaussian' (allowed: cubic_spline, wendland_c2, quintic)");
  }
}

TEST(FailureCriterionTable, EveryKindHasOneRowAndItsParametersAreKnown) {
  std::set<std::string> parameters;
  for (const FailureParameterInfo& p : failure_parameter_table) parameters.insert(p.name);
  std::set<int> kinds;
  for (const FailureCriterionInfo& c : failure_criterion_table) {
    EXPECT_TRUE(kinds.insert(static_cast<int>(c.kind)).second) << c.name;
    EXPECT_EQ(failure_kind_from_name(c.name), c.kind);
    EXPECT_STREQ(failure_kind_name(c.kind), c.name);
    std::string words = c.parameters, word;
    for (std::size_t at = 0; at <= words.size(); ++at) {
      if (at == words.size() || words[at] == ' ') {
        if (!word.empty()) {
          EXPECT_EQ(parameters.count(word), 1u) << c.name << " reads unknown " << word;
        }
        word.clear();
      } else {
        word += words[at];
      }
    }
  }
  EXPECT_EQ(kinds.size(), 6u);  // None .. Stretch
}
