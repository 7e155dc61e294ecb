// fit.json (layout in fit_result.hpp) and the fit directory.
#include "tilth/calibration/fit/fit_result.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <unistd.h>

namespace tilth::calibration {

namespace fs = std::filesystem;

namespace {
nlohmann::json num(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }
double num(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}
nlohmann::json matrix(const std::vector<std::vector<double>>& m) {
  nlohmann::json j = nlohmann::json::array();
  for (const auto& row : m) {
    nlohmann::json r = nlohmann::json::array();
    for (double x : row) r.push_back(num(x));
    j.push_back(r);
  }
  return j;
}
std::vector<std::vector<double>> matrix(const nlohmann::json& j) {
  std::vector<std::vector<double>> m;
  for (const auto& row : j) {
    std::vector<double> r;
    for (const auto& x : row) r.push_back(num(x));
    m.push_back(r);
  }
  return m;
}
const char* loss_name(LossType t) { return t == LossType::huber ? "huber" : t == LossType::cauchy ? "cauchy" : "none"; }
}  // namespace

ParameterMap FitResult::values() const {
  ParameterMap m;
  for (const auto& p : parameters) m[p.name] = p.value;
  return m;
}

const FittedParameter& FitResult::parameter(const std::string& name) const {
  for (const auto& p : parameters)
    if (p.name == name) return p;
  throw std::invalid_argument("fit result has no parameter '" + name + "'");
}

std::vector<double> FitResult::residuals() const {
  std::vector<double> r;
  for (const auto& p : points) r.push_back(p.residual);
  return r;
}

std::vector<std::pair<std::string, std::size_t>> failure_reasons(const std::vector<FailureRecord>& failures) {
  std::vector<std::pair<std::string, std::size_t>> out;
  for (const auto& f : failures) {
    std::string why = f.error.substr(0, f.error.find('('));
    while (!why.empty() && (why.back() == ' ' || why.back() == ':')) why.pop_back();
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == why; });
    if (it == out.end()) out.emplace_back(why, 1);
    else ++it->second;
  }
  return out;
}

std::string describe_dropped_replicates(const PointResult& p) {
  if (p.dropped.empty()) return "";
  std::string out = p.dataset + " " + p.label + " (" + p.observable + "): the mean of the replicates that succeeded, without ";
  for (std::size_t i = 0; i < p.dropped.size(); ++i) out += (i ? "; " : "") + p.dropped[i];
  return out;
}

std::string describe_widened_step(const WidenedStep& w) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                ": its final difference was within the prediction's scatter (signal/noise energy %.3g at step %.3g "
                "of the unit box); measured again at %.3g (%.3g)",
                w.signal_to_noise, w.step, w.widened_step, w.widened_signal_to_noise);
  return w.parameter + buf;
}

nlohmann::json fit_result_to_json(const FitResult& r) {
  nlohmann::json j;
  j["format"] = "tilth.fit/1";
  j["job_file"] = r.job_file;
  j["job_name"] = r.job_name;
  j["optimiser"] = r.optimiser;
  j["seed"] = r.seed;
  j["loss"] = {{"type", loss_name(r.loss.type)}, {"scale", r.loss.scale}};
  j["converged"] = r.converged;
  j["message"] = r.message;
  nlohmann::json ps = nlohmann::json::array();
  for (const auto& p : r.parameters)
    ps.push_back({{"name", p.name}, {"unit", p.unit}, {"value", num(p.value)}, {"start", num(p.start)},
                  {"lower", num(p.lower)}, {"upper", num(p.upper)}, {"scale", p.scale == Scale::log ? "log" : "linear"},
                  {"free", p.free}, {"fixed", p.fixed}, {"tie", p.tie.empty() ? nlohmann::json(nullptr) : nlohmann::json(p.tie)},
                  {"se", num(p.se)}, {"interval", {num(p.interval_lo), num(p.interval_hi)}},
                  {"identified", p.identified}, {"at_bound", p.at_bound},
                  {"data_only_half_width", num(p.data_only_half_width)}});
  j["parameters"] = ps;
  j["free_parameters"] = r.free_parameters;
  j["covariance"] = matrix(r.covariance);
  j["correlation"] = matrix(r.correlation);
  nlohmann::json ns = nlohmann::json::array();
  for (const auto& d : r.identifiability.null_space)
    ns.push_back({{"log_vector", d.log_vector}, {"combination", d.combination}, {"description", d.description}});
  nlohmann::json sv = nlohmann::json::array();
  for (double s : r.identifiability.singular_values) sv.push_back(num(s));
  j["identifiability"] = {{"rank", r.identifiability.rank}, {"n_free", r.identifiability.n_free}, {"space", "unit box"},
                          {"singular_values", sv}, {"null_space", ns}};
  if (!r.identifiability.widened_steps.empty()) {
    nlohmann::json ws = nlohmann::json::array();
    for (const auto& w : r.identifiability.widened_steps)
      ws.push_back({{"parameter", w.parameter}, {"step", num(w.step)}, {"widened_step", num(w.widened_step)},
                    {"signal_to_noise", num(w.signal_to_noise)}, {"widened_signal_to_noise", num(w.widened_signal_to_noise)}});
    j["identifiability"]["widened_steps"] = ws;
  }
  nlohmann::json pts = nlohmann::json::array();
  for (const auto& p : r.points) {
    pts.push_back({{"dataset", p.dataset}, {"label", p.label}, {"observable", p.observable}, {"covariates", p.covariates},
                   {"series_axis", p.series_axis}, {"measured", num(p.measured)}, {"sigma", num(p.sigma)},
                   {"prediction", num(p.prediction)}, {"prediction_se", num(p.prediction_se)}, {"prediction_scatter_se", num(p.scatter_se)}, {"ok", p.ok},
                   {"error", p.error}, {"residual", num(p.residual)}});
    // Only when a replicate was left out, so a fit on complete replicates writes what it always did.
    if (!p.dropped.empty()) pts.back()["replicates_dropped"] = p.dropped;
  }
  j["points"] = pts;
  j["jacobian"] = {{"rows", r.jacobian.size()}, {"columns", r.free_parameters}, {"values", matrix(r.jacobian)}};
  j["chi2"] = num(r.chi2);
  j["dof"] = r.dof;
  j["p_value"] = num(r.p_value);
  j["covariance_scale"] = num(r.covariance_scale);
  j["n_points"] = r.n_points;
  j["objective"] = num(r.objective);
  j["simulations"] = r.simulations;
  j["requests"] = r.requests;
  j["failed_simulations"] = r.failed_simulations;
  j["wall_s"] = r.wall_s;
  nlohmann::json h = nlohmann::json::array();
  for (const auto& e : r.history)
    h.push_back({{"evaluation", e.evaluation}, {"stage", e.stage}, {"objective", num(e.objective)}, {"best", num(e.best)}});
  j["history"] = h;
  nlohmann::json fails = nlohmann::json::array();
  for (const auto& f : r.failures) {
    nlohmann::json par = nlohmann::json::object();
    for (const auto& [k, x] : f.parameters) par[k] = num(x);
    fails.push_back({{"evaluation", f.evaluation}, {"stage", f.stage}, {"parameters", par}, {"error", f.error},
                     {"points", f.points}});
  }
  j["failures"] = fails;
  j["failures_omitted"] = r.failures_omitted;
  nlohmann::json st = nlohmann::json::array();
  for (const auto& s : r.stages) {
    nlohmann::json e = {{"name", s.name}, {"type", s.type}, {"datasets", s.datasets}, {"free", s.free},
                        {"objective", num(s.objective)}, {"evaluations", s.evaluations}};
    nlohmann::json v = nlohmann::json::object(), se = nlohmann::json::object();
    for (const auto& [k, x] : s.values) v[k] = num(x);
    for (const auto& [k, x] : s.se) se[k] = num(x);
    e["values"] = v;
    e["se"] = se;
    if (!s.per_point.empty()) {
      nlohmann::json pp = nlohmann::json::array();
      for (const auto& q : s.per_point)
        pp.push_back({{"covariate", q.covariate}, {"x", q.x}, {"value", num(q.value)}, {"se", num(q.se)}, {"used_in_line", q.used_in_line}});
      e["per_point"] = pp;
    }
    st.push_back(e);
  }
  j["stages"] = st;
  if (!r.emulator.is_null()) j["emulator"] = r.emulator;
  if (!r.findings.empty()) j["findings"] = r.findings;
  return j;
}

FitResult fit_result_from_json(const nlohmann::json& j) {
  if (j.value("format", std::string()) != "tilth.fit/1") throw std::runtime_error("not a tilth fit result (format != tilth.fit/1)");
  FitResult r;
  r.job_file = j.value("job_file", "");
  r.job_name = j.value("job_name", "");
  r.optimiser = j.value("optimiser", "");
  r.seed = j.value("seed", std::uint64_t{0});
  const std::string lt = j.at("loss").value("type", "none");
  r.loss.type = lt == "huber" ? LossType::huber : lt == "cauchy" ? LossType::cauchy : LossType::none;
  r.loss.scale = j.at("loss").value("scale", 1.0);
  r.converged = j.value("converged", false);
  r.message = j.value("message", "");
  for (const auto& p : j.at("parameters")) {
    FittedParameter f;
    f.name = p.at("name");
    f.unit = p.value("unit", "");
    f.value = num(p.at("value"));
    f.start = num(p.at("start"));
    f.lower = num(p.at("lower"));
    f.upper = num(p.at("upper"));
    f.scale = p.value("scale", "linear") == "log" ? Scale::log : Scale::linear;
    f.free = p.value("free", false);
    f.fixed = p.value("fixed", false);
    f.tie = p.at("tie").is_string() ? p.at("tie").get<std::string>() : "";
    f.se = num(p.at("se"));
    f.interval_lo = num(p.at("interval")[0]);
    f.interval_hi = num(p.at("interval")[1]);
    f.identified = p.value("identified", true);
    f.at_bound = p.value("at_bound", false);
    if (p.contains("data_only_half_width")) f.data_only_half_width = num(p.at("data_only_half_width"));
    r.parameters.push_back(f);
  }
  r.free_parameters = j.at("free_parameters").get<std::vector<std::string>>();
  r.covariance = matrix(j.at("covariance"));
  r.correlation = matrix(j.at("correlation"));
  const auto& id = j.at("identifiability");
  r.identifiability.rank = id.value("rank", 0);
  r.identifiability.n_free = id.value("n_free", 0);
  for (const auto& s : id.at("singular_values")) r.identifiability.singular_values.push_back(num(s));
  for (const auto& d : id.at("null_space"))
    r.identifiability.null_space.push_back(
        {d.at("log_vector").get<std::map<std::string, double>>(), d.value("combination", ""), d.value("description", "")});
  if (id.contains("widened_steps"))
    for (const auto& w : id.at("widened_steps"))
      r.identifiability.widened_steps.push_back({w.value("parameter", ""), num(w.at("step")), num(w.at("widened_step")),
                                                 num(w.at("signal_to_noise")), num(w.at("widened_signal_to_noise"))});
  for (const auto& p : j.at("points")) {
    PointResult q;
    q.dataset = p.value("dataset", "");
    q.label = p.value("label", "");
    q.observable = p.value("observable", "");
    q.series_axis = p.value("series_axis", "");
    q.covariates = p.at("covariates").get<std::map<std::string, double>>();
    q.measured = num(p.at("measured"));
    q.sigma = num(p.at("sigma"));
    q.prediction = num(p.at("prediction"));
    q.prediction_se = num(p.at("prediction_se"));
    if (p.contains("prediction_scatter_se")) q.scatter_se = num(p.at("prediction_scatter_se"));
    q.ok = p.value("ok", true);
    q.error = p.value("error", "");
    q.residual = num(p.at("residual"));
    if (p.contains("replicates_dropped")) q.dropped = p.at("replicates_dropped").get<std::vector<std::string>>();
    r.points.push_back(q);
  }
  r.jacobian = matrix(j.at("jacobian").at("values"));
  r.chi2 = num(j.at("chi2"));
  r.dof = j.value("dof", 0);
  r.p_value = num(j.at("p_value"));
  r.covariance_scale = j.value("covariance_scale", 1.0);
  r.n_points = j.value("n_points", 0);
  r.objective = num(j.at("objective"));
  r.simulations = j.value("simulations", std::size_t{0});
  r.requests = j.value("requests", std::size_t{0});
  r.failed_simulations = j.value("failed_simulations", std::size_t{0});
  r.wall_s = j.value("wall_s", 0.0);
  for (const auto& e : j.at("history"))
    r.history.push_back({e.value("evaluation", 0), e.value("stage", ""), num(e.at("objective")), num(e.at("best"))});
  // Absent in fit.json files written before failure records existed.
  for (const auto& e : j.value("failures", nlohmann::json::array())) {
    FailureRecord f;
    f.evaluation = e.value("evaluation", 0);
    f.stage = e.value("stage", "");
    const nlohmann::json parameters = e.value("parameters", nlohmann::json::object());  // outlives the loop
    for (const auto& [k, x] : parameters.items()) f.parameters[k] = num(x);
    f.error = e.value("error", "");
    f.points = e.value("points", std::vector<std::string>{});
    r.failures.push_back(std::move(f));
  }
  r.failures_omitted = j.value("failures_omitted", std::size_t{0});
  for (const auto& s : j.at("stages")) {
    StageResult sr;
    sr.name = s.value("name", "");
    sr.type = s.value("type", "fit");
    sr.datasets = s.at("datasets").get<std::vector<std::string>>();
    sr.free = s.at("free").get<std::vector<std::string>>();
    for (const auto& [k, v] : s.at("values").items()) sr.values[k] = num(v);
    for (const auto& [k, v] : s.at("se").items()) sr.se[k] = num(v);
    sr.objective = num(s.at("objective"));
    sr.evaluations = s.value("evaluations", 0);
    if (s.contains("per_point"))
      for (const auto& q : s.at("per_point"))
        sr.per_point.push_back({q.value("covariate", ""), num(q.at("x")), num(q.at("value")), num(q.at("se")), q.value("used_in_line", false)});
    r.stages.push_back(sr);
  }
  if (j.contains("emulator")) r.emulator = j.at("emulator");
  r.findings = j.value("findings", std::vector<std::string>{});
  return r;
}

void write_file_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write '" + tmp + "'");
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("writing '" + tmp + "' failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + tmp + "' to '" + path + "': " + ec.message());
}

namespace {
nlohmann::json summary(const FitResult& r) {
  nlohmann::json s;
  s["job_name"] = r.job_name;
  s["optimiser"] = r.optimiser;
  s["converged"] = r.converged;
  nlohmann::json ps = nlohmann::json::array();
  for (const auto& p : r.parameters)
    ps.push_back({{"name", p.name}, {"unit", p.unit}, {"value", num(p.value)}, {"se", num(p.se)},
                  {"interval", {num(p.interval_lo), num(p.interval_hi)}},
                  {"status", p.tie.empty() ? (p.free ? (p.identified ? "fitted" : "not identified") : "fixed") : "tied " + p.tie}});
  s["parameters"] = ps;
  nlohmann::json ns = nlohmann::json::array();
  for (const auto& d : r.identifiability.null_space) ns.push_back(d.description);
  s["not_identified"] = ns;
  double rms = 0;
  for (const auto& p : r.points) rms += p.residual * p.residual;
  s["rms_whitened_residual"] = r.points.empty() ? nlohmann::json(nullptr) : num(std::sqrt(rms / static_cast<double>(r.points.size())));
  s["chi2"] = num(r.chi2);
  s["dof"] = r.dof;
  s["p_value"] = num(r.p_value);
  s["simulations"] = r.simulations;
  s["failed_simulations"] = r.failed_simulations;
  nlohmann::json reasons = nlohmann::json::array();
  for (const auto& [why, n] : failure_reasons(r.failures)) reasons.push_back({{"reason", why}, {"evaluations", n}});
  s["failure_reasons"] = reasons;
  s["wall_s"] = r.wall_s;
  return s;
}
}  // namespace

void write_fit_directory(const std::string& dir, const Job& job, const FitResult& r) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create output directory '" + dir + "': " + ec.message());
  const std::string job_path = (fs::path(dir) / "job.json").string();
  write_file_atomically(job_path, job.to_json().dump(2) + "\n");
  write_file_atomically((fs::path(dir) / "report.json").string(), summary(r).dump(2) + "\n");
  FitResult copy = r;
  copy.job_file = fs::absolute(job_path).lexically_normal().string();
  write_file_atomically((fs::path(dir) / "fit.json").string(), fit_result_to_json(copy).dump(1) + "\n");
}

FitDirectory read_fit_directory(const std::string& dir) {
  const fs::path fit = fs::path(dir) / "fit.json";
  if (!fs::is_directory(dir)) throw std::runtime_error("'" + dir + "' is not a directory (expected the --out DIR of tilth fit)");
  if (!fs::exists(fit)) throw std::runtime_error("'" + dir + "' holds no finished fit: fit.json is missing");
  std::ifstream in(fit);
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + fit.string() + "' is not valid JSON: " + e.what());
  }
  FitDirectory out;
  try {
    out.fit = fit_result_from_json(j);
  } catch (const std::exception& e) {
    throw std::runtime_error("'" + fit.string() + "': " + e.what());
  }
  out.job = load_job((fs::path(dir) / "job.json").string());
  return out;
}

}  // namespace tilth::calibration
