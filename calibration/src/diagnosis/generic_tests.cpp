#include "tilth/calibration/diagnosis/generic_tests.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>

#include <fmt/format.h>

namespace tilth::calibration {

namespace {
struct Shape {
  std::string name;
  std::function<double(double)> f;
};

std::string describe(const GenericTest& t, double gamma) {
  const bool up = gamma > 0.0;
  const std::string resid = t.observable + " residual (measured − model)";
  if (t.shape == "offset")
    return fmt::format("{} is offset: the model {} it by a constant", t.observable,
                       up ? "under-predicts" : "over-predicts");
  const std::string& x = t.covariate;
  if (t.shape == "linear") return fmt::format("{} {} linearly with {}", resid, up ? "rises" : "falls", x);
  if (t.shape == "quadratic") return fmt::format("{} {} with {}²", resid, up ? "rises" : "falls", x);
  if (t.shape == "inverse")
    return fmt::format("{} {} with 1/{} (the model {} most at low {})", resid, up ? "rises" : "falls", x,
                       up ? "under-predicts" : "over-predicts", x);
  return fmt::format("{} steps {} above {} = {:.4g}", resid, up ? "up" : "down", x, t.step_at);
}
}  // namespace

std::vector<GenericTest> generic_covariate_tests(const TestedRows& rows, const ResidualProjector& M,
                                                 const ScoreTestOptions& options, double alpha) {
  const Eigen::Index n = static_cast<Eigen::Index>(rows.rows.size());
  std::map<std::string, std::vector<Eigen::Index>> by_observable;
  for (Eigen::Index k = 0; k < n; ++k) by_observable[rows.rows[k].observable].push_back(k);

  std::vector<GenericTest> out;
  auto run = [&](GenericTest t, const std::vector<Eigen::Index>& idx, const std::vector<double>& b) {
    Eigen::MatrixXd Z = Eigen::MatrixXd::Zero(n, 1);
    for (std::size_t m = 0; m < idx.size(); ++m) Z(idx[m], 0) = b[m] / rows.rows[idx[m]].scale;
    t.n_rows = static_cast<int>(idx.size());
    t.test = score_test(rows.r, M, Z, options);
    out.push_back(std::move(t));
  };

  const std::vector<Shape> shapes = {{"linear", [](double x) { return x; }},
                                     {"quadratic", [](double x) { return x * x; }},
                                     {"inverse", [](double x) { return 1.0 / x; }}};
  for (const auto& [obs, idx] : by_observable) {
    GenericTest off;
    off.observable = obs;
    off.shape = "offset";
    run(off, idx, std::vector<double>(idx.size(), 1.0));

    // Covariates every row of this observable carries.
    std::set<std::string> names;
    for (const auto& [name, v] : rows.rows[idx.front()].covariates) names.insert(name);
    for (Eigen::Index k : idx)
      for (auto it = names.begin(); it != names.end();)
        it = rows.rows[k].covariates.count(*it) ? std::next(it) : names.erase(it);
    for (const auto& cov : names) {
      std::vector<double> x;
      for (Eigen::Index k : idx) x.push_back(rows.rows[k].covariates.at(cov));
      const std::set<double> distinct(x.begin(), x.end());
      if (distinct.size() < 3) continue;
      const bool positive = *distinct.begin() > 0.0;
      // Raw (uncentred) shapes: δ = γ b(x) exactly as the shape says, so a planted v² term matches
      // the quadratic basis, not a mix of "quadratic about the mean" and an offset. Whatever part of
      // b the fitted parameters can absorb is removed by M (the projection orthogonal to J's
      // columns), so each shape is tested on what re-tuning cannot mimic.
      auto basis = [&](const std::function<double(double)>& f) {
        std::vector<double> b;
        for (double xi : x) b.push_back(f(xi));
        return b;
      };
      for (const auto& s : shapes) {
        if (s.name == "inverse" && !positive) continue;
        GenericTest t;
        t.observable = obs;
        t.covariate = cov;
        t.shape = s.name;
        run(t, idx, basis(s.f));
      }
      std::vector<double> sorted(distinct.begin(), distinct.end());
      const double median = sorted[(sorted.size() - 1) / 2];
      GenericTest t;
      t.observable = obs;
      t.covariate = cov;
      t.shape = "step";
      t.step_at = median;
      run(t, idx, basis([median](double xi) { return xi > median ? 1.0 : 0.0; }));
    }
  }

  const int m = static_cast<int>(out.size());
  std::map<std::string, std::size_t> best;
  for (std::size_t i = 0; i < out.size(); ++i) {
    GenericTest& t = out[i];
    t.p_bonferroni = bonferroni(t.test.p_value, m);
    t.significant = !t.test.confounded && t.p_bonferroni < alpha;
    const double g = t.test.gamma_one_step.size() ? t.test.gamma_one_step(0) : 0.0;
    t.sentence = describe(t, g);
    const std::string key = t.observable + "|" + t.covariate;
    if (!t.test.confounded && (!best.count(key) || out[best[key]].test.LM < t.test.LM)) best[key] = i;
  }
  for (const auto& [key, i] : best) out[i].best_for_covariate = true;
  std::stable_sort(out.begin(), out.end(), [](const GenericTest& a, const GenericTest& b) {
    if (a.test.confounded != b.test.confounded) return !a.test.confounded;
    return a.test.LM > b.test.LM;
  });
  return out;
}

}  // namespace tilth::calibration
