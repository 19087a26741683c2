// Every contact record a run writes obeys the contact laws: contacts.csv of shipped contact scenes, read back
// from the file, record by record. Normal force = f . n; |f_t| <= mu f_n (to 1e-9 of f_n); f_n >= 0; and a
// force-limited advancer never pushes beyond its limit. The end-of-step gaps are printed, not asserted: a force of
// an earlier contact pass can end the step across a gap that a later pass opened.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include "../temp_folder.hpp"
#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/run.hpp"

namespace mcrsim {
namespace {

struct RecordCheck {
  long records = 0, normal = 0, coulomb = 0, pulling = 0, open = 0;
  double worst_ratio = 0.0;  // largest |f_t| / (mu f_n), 1 on the cone
  double widest = 0.0;       // largest end-of-step gap of a record, m (a force across it)
  double deepest = 0.0;      // most negative end-of-step gap, m (the rod's surface left in the wall)
};

RecordCheck check_records(const std::filesystem::path& file, double mu, double gap_tolerance) {
  const NumericCsv csv = read_numeric_csv(file);
  const auto col = [&](const char* name) { return csv.require(name, name); };
  const Eigen::Index nx = col("nx"), fx = col("fx"), fn = col("normal_force"), gap = col("gap");
  RecordCheck r;
  for (Eigen::Index i = 0; i < csv.rows(); ++i) {
    const Eigen::Vector3d n = csv.values.row(i).segment<3>(nx).transpose();
    const Eigen::Vector3d f = csv.values.row(i).segment<3>(fx).transpose();
    const double normal = csv.values(i, fn);
    const Eigen::Vector3d tangential = f - f.dot(n) * n;
    ++r.records;
    if (std::abs(f.dot(n) - normal) > 1e-12 * f.norm()) ++r.normal;
    if (tangential.norm() > mu * normal + 1e-9 * normal) ++r.coulomb;
    if (normal < 0.0) ++r.pulling;
    if (csv.values(i, gap) > gap_tolerance) ++r.open;
    if (mu > 0.0 && normal > 0.0) r.worst_ratio = std::max(r.worst_ratio, tangential.norm() / (mu * normal));
    r.widest = std::max(r.widest, csv.values(i, gap));
    r.deepest = std::min(r.deepest, csv.values(i, gap));
  }
  return r;
}

struct Case {
  std::string scene;
  double gap_tolerance;  // m: records with a wider end-of-step gap are counted (printed)
};

class ContactRecords : public testing::TestWithParam<Case> {};

TEST_P(ContactRecords, ObeyCoulombAndComplementarity) {
  const Case& c = GetParam();
  const Scene scene = load_scene(std::filesystem::path(MCRSIM_SOURCE_DIR) / "scenes" / c.scene);
  const RunPlan plan = plan_run(scene, std::nullopt, std::nullopt);
  const auto out = test::fresh_folder("records_" + scene.name);
  const RunResult result = run_scene(scene, plan.inputs, plan.duration, out);
  ASSERT_TRUE(result.finished()) << result.error;
  const RecordCheck r = check_records(out / "contacts.csv", scene.contact.friction, c.gap_tolerance);
  std::printf(
      "%s: %ld records, f_n != f.n: %ld, |f_t| > mu f_n: %ld (largest |f_t| / mu f_n = %.15f), pulling: %ld, "
      "open (gap > %.0f um): %ld; end-of-step gaps %.2f .. %.2f um\n",
      c.scene.c_str(), r.records, r.normal, r.coulomb, r.worst_ratio, r.pulling, 1e6 * c.gap_tolerance, r.open,
      1e6 * r.deepest, 1e6 * r.widest);
  EXPECT_GT(r.records, 100);
  EXPECT_EQ(r.normal, 0);
  EXPECT_EQ(r.coulomb, 0);
  EXPECT_EQ(r.pulling, 0);
  if (const auto& limit = scene.instrument.max_advancer_force) {
    const NumericCsv advancer = read_numeric_csv(out / "advancer.csv");
    const Eigen::Index force = advancer.require("advancer_force", "the advancer force");
    const Eigen::Index stalled = advancer.require("stalled", "the stall flag");
    long over = 0;
    for (Eigen::Index i = 0; i < advancer.rows(); ++i) {
      // A step whose push would exceed the limit is not pushed: any force above it is a held instrument's.
      if (advancer.values(i, force) > *limit && advancer.values(i, stalled) == 0.0 &&
          (i == 0 || advancer.values(i, 1) > advancer.values(i - 1, 1))) {
        ++over;
      }
    }
    EXPECT_EQ(over, 0) << "pushes that took the advancer force above " << *limit << " N";
  }
}

std::string case_name(const testing::TestParamInfo<Case>& p) {
  return p.param.scene.substr(0, p.param.scene.find('.'));
}

INSTANTIATE_TEST_SUITE_P(Shipped, ContactRecords,
                         testing::Values(Case{"planar_vasculature.yaml", 25e-6}, Case{"aortic_arch_medium.yaml", 25e-6},
                                         Case{"ica_aneurysm_medium.yaml", 25e-6}),
                         case_name);

}  // namespace
}  // namespace mcrsim
