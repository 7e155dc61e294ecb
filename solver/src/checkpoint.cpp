// HDF5 checkpoints (C API). Every dataset is a flat 1-D array; Vec3 arrays are stored as 3N
// doubles. The file carries a format tag so a foreign HDF5 file is rejected with a clear message.
#include "tilth/solver/checkpoint.hpp"

#include <hdf5.h>

#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace tilth::solver {

struct CheckpointAccess {
  static void save(const System& s, const std::string& path);
  static void load(System& s, const std::string& path);
};

namespace {

constexpr const char* kFormat = "tilth-solver-checkpoint-1";

template <class T>
hid_t h5type();
template <>
hid_t h5type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t h5type<std::uint32_t>() { return H5T_NATIVE_UINT32; }
template <>
hid_t h5type<std::int32_t>() { return H5T_NATIVE_INT32; }
template <>
hid_t h5type<std::uint8_t>() { return H5T_NATIVE_UINT8; }
template <>
hid_t h5type<std::int64_t>() { return H5T_NATIVE_INT64; }

class File {
 public:
  File(const std::string& path, bool write) : path_(path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    if (write) {
      id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
      if (id_ < 0) fail("cannot create the file");
    } else {
      if (!std::filesystem::exists(path)) fail("file does not exist");
      if (H5Fis_hdf5(path.c_str()) <= 0) fail("not an HDF5 file (or truncated)");
      id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      if (id_ < 0) fail("cannot open (truncated or damaged HDF5 file)");
    }
  }
  ~File() {
    if (id_ >= 0) H5Fclose(id_);
  }
  File(const File&) = delete;
  File& operator=(const File&) = delete;
  [[noreturn]] void fail(const std::string& what) const { throw std::runtime_error("checkpoint '" + path_ + "': " + what); }

  template <class T>
  void put(const std::string& name, const T* data, std::size_t n) {
    hsize_t dims[1] = {static_cast<hsize_t>(n)};
    hid_t space = H5Screate_simple(1, dims, nullptr);
    hid_t ds = H5Dcreate2(id_, name.c_str(), h5type<T>(), space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    herr_t st = ds >= 0 && n > 0 ? H5Dwrite(ds, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) : 0;
    if (ds >= 0) H5Dclose(ds);
    H5Sclose(space);
    if (ds < 0 || st < 0) fail("cannot write dataset '" + name + "'");
  }
  template <class T>
  void put(const std::string& name, const std::vector<T>& v) { put(name, v.data(), v.size()); }
  void put(const std::string& name, const std::vector<Vec3>& v) { put(name, v.empty() ? nullptr : v[0].data(), 3 * v.size()); }
  void put_string(const std::string& name, const std::string& s) {
    std::vector<std::uint8_t> b(s.begin(), s.end());
    put(name, b);
  }
  template <class T>
  void put_scalar(const std::string& name, T v) { put(name, &v, 1); }

  template <class T>
  std::vector<T> get(const std::string& name) const {
    hid_t ds = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    if (ds < 0) fail("dataset '" + name + "' is missing (truncated or not a tilth checkpoint)");
    hid_t space = H5Dget_space(ds);
    hssize_t n = H5Sget_simple_extent_npoints(space);
    std::vector<T> out(static_cast<std::size_t>(n < 0 ? 0 : n));
    herr_t st = n > 0 ? H5Dread(ds, h5type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) : 0;
    H5Sclose(space);
    H5Dclose(ds);
    if (n < 0 || st < 0) fail("cannot read dataset '" + name + "' (truncated file?)");
    return out;
  }
  std::vector<Vec3> get_vec3(const std::string& name, std::size_t expect) const {
    auto d = get<double>(name);
    if (d.size() != 3 * expect) fail("dataset '" + name + "' has " + std::to_string(d.size()) + " values, expected " + std::to_string(3 * expect));
    std::vector<Vec3> out(expect);
    for (std::size_t k = 0; k < expect; ++k) out[k] = Vec3(d[3 * k], d[3 * k + 1], d[3 * k + 2]);
    return out;
  }
  template <class T>
  std::vector<T> get_n(const std::string& name, std::size_t expect) const {
    auto d = get<T>(name);
    if (d.size() != expect) fail("dataset '" + name + "' has " + std::to_string(d.size()) + " values, expected " + std::to_string(expect));
    return d;
  }
  std::string get_string(const std::string& name) const {
    auto b = get<std::uint8_t>(name);
    return std::string(b.begin(), b.end());
  }
  template <class T>
  T get_scalar(const std::string& name) const { return get_n<T>(name, 1)[0]; }

 private:
  std::string path_;
  hid_t id_ = -1;
};

std::vector<double> pack(const ContactModel& c) {
  return {static_cast<double>(c.stiffness), c.kn, c.ks, c.E, c.kappa, c.mu, static_cast<double>(c.damping),
          c.cn, c.cs, c.beta_n, c.beta_s, c.tension_cutoff ? 1.0 : 0.0};
}
ContactModel unpack(const std::vector<double>& v, std::size_t o) {
  ContactModel c;
  c.stiffness = static_cast<StiffnessMode>(static_cast<int>(v[o + 0]));
  c.kn = v[o + 1];
  c.ks = v[o + 2];
  c.E = v[o + 3];
  c.kappa = v[o + 4];
  c.mu = v[o + 5];
  c.damping = static_cast<DampingMode>(static_cast<int>(v[o + 6]));
  c.cn = v[o + 7];
  c.cs = v[o + 8];
  c.beta_n = v[o + 9];
  c.beta_s = v[o + 10];
  c.tension_cutoff = v[o + 11] != 0.0;
  return c;
}
constexpr std::size_t kMaterialSize = 12;

// The per-pair fields the contact parts registered, one "name:width:odd|even" line each: saved
// with the pairs and compared on load, so a checkpoint only loads into a system built alike.
std::string pair_fields_signature(const PairList& pairs) {
  std::string fields;
  for (const auto& fl : pairs.fields()) fields += fl.name + ":" + std::to_string(fl.width) + (fl.odd ? ":odd" : ":even") + "\n";
  return fields;
}

}  // namespace

void CheckpointAccess::save(const System& s, const std::string& path) {
  if (!s.prepared_) throw std::runtime_error("checkpoint '" + path + "': the system was never prepared (nothing to save)");
  File f(path, true);
  f.put_string("format", kFormat);
  const Balls& b = s.balls;
  f.put_scalar<std::int64_t>("balls_n", static_cast<std::int64_t>(b.size()));
  f.put("balls_x", b.x);
  f.put("balls_v", b.v);
  f.put("balls_w", b.w);
  f.put("balls_f", b.f);
  f.put("balls_t", b.t);
  f.put("balls_r", b.r);
  f.put("balls_m", b.m);
  f.put("balls_inv_m", b.inv_m);
  f.put("balls_inv_I", b.inv_I);
  f.put("balls_id", b.id);
  f.put_scalar<std::uint32_t>("balls_next_id", b.next_id);
  // pairs
  const PairList& P = s.pairs_;
  f.put_scalar<std::int64_t>("pairs_n", static_cast<std::int64_t>(P.size()));
  f.put("pairs_a", P.a);
  f.put("pairs_b", P.b);
  f.put("pairs_fs", P.fs);
  f.put("pairs_fn", P.fn);
  f.put("pairs_flags", P.flags);
  f.put("pairs_extra", P.extra);
  f.put("pairs_adj_start", P.adj_start);
  f.put("pairs_adj_pair", P.adj_pair);
  f.put_string("pairs_fields", pair_fields_signature(P));
  // wall contacts
  const WallContacts& wc = s.wall_contacts_;
  f.put_scalar<std::int64_t>("wc_n", static_cast<std::int64_t>(wc.size()));
  f.put("wc_start", wc.start);
  f.put("wc_ball", wc.ball);
  f.put("wc_wall", wc.wall);
  f.put("wc_tri", wc.tri);
  f.put("wc_fs", wc.fs);
  f.put("wc_touching", wc.touching);
  f.put("wc_force", wc.force);
  f.put("wc_point", wc.point);
  f.put("wc_feature", wc.feature);
  f.put("wc_overlap", wc.overlap);
  // walls
  f.put_scalar<std::int64_t>("walls_n", static_cast<std::int64_t>(s.walls.size()));
  for (std::size_t k = 0; k < s.walls.size(); ++k) {
    const Wall& w = s.walls[k];
    const std::string p = "wall" + std::to_string(k) + "_";
    f.put_string(p + "name", w.name);
    f.put_scalar<std::int32_t>(p + "kind", static_cast<std::int32_t>(w.kind));
    f.put(p + "material", pack(w.material));
    std::vector<Vec3> pose = {w.position, w.velocity, w.angular_velocity, w.normal_body, w.force, w.torque,
                              w.rotation.col(0), w.rotation.col(1), w.rotation.col(2)};
    f.put(p + "pose", pose);
    f.put_scalar<std::int64_t>(p + "contacts", static_cast<std::int64_t>(w.contacts));
    f.put(p + "vertices", w.mesh.vertices);
    std::vector<std::uint32_t> tris;
    for (const auto& t : w.mesh.triangles) tris.insert(tris.end(), t.begin(), t.end());
    f.put(p + "triangles", tris);
    f.put(p + "ref", s.wall_ref_[k]);
  }
  // law, options, clocks
  f.put("contact", pack(s.contact));
  const SystemOptions& o = s.options;
  f.put("options", std::vector<double>{o.gravity.x(), o.gravity.y(), o.gravity.z(), o.dt, o.dt_safety, o.skin,
                                       o.local_damping, static_cast<double>(o.threads), static_cast<double>(o.resort_every),
                                       o.wall_stiffness_cap, o.max_step_travel});
  f.put("x_ref", s.x_ref_);
  f.put("clock", std::vector<double>{s.time_, s.dt_, s.skin_, s.range_, s.max_disp_});
  f.put("counters", std::vector<std::int64_t>{s.step_, s.rebuilds_, s.rebuild_requested_ ? 1 : 0});
}

void CheckpointAccess::load(System& s, const std::string& path) {
  File f(path, false);
  std::string fmt;
  try {
    fmt = f.get_string("format");
  } catch (const std::runtime_error&) {
    f.fail("not a tilth checkpoint (no 'format' dataset)");
  }
  if (fmt != kFormat) f.fail("unsupported format '" + fmt + "' (expected " + kFormat + ")");
  const auto n = static_cast<std::size_t>(f.get_scalar<std::int64_t>("balls_n"));
  Balls b;
  b.x = f.get_vec3("balls_x", n);
  b.v = f.get_vec3("balls_v", n);
  b.w = f.get_vec3("balls_w", n);
  b.f = f.get_vec3("balls_f", n);
  b.t = f.get_vec3("balls_t", n);
  b.r = f.get_n<double>("balls_r", n);
  b.m = f.get_n<double>("balls_m", n);
  b.inv_m = f.get_n<double>("balls_inv_m", n);
  b.inv_I = f.get_n<double>("balls_inv_I", n);
  b.id = f.get_n<std::uint32_t>("balls_id", n);
  b.next_id = f.get_scalar<std::uint32_t>("balls_next_id");
  // pairs: the fields registered by the parts already added must match the file
  const std::string fields = pair_fields_signature(s.pairs_);
  const std::string file_fields = f.get_string("pairs_fields");
  if (fields != file_fields)
    f.fail("per-pair fields differ: file has [" + file_fields + "], this system has [" + fields +
           "] (add the same contact parts before loading)");
  const auto np = static_cast<std::size_t>(f.get_scalar<std::int64_t>("pairs_n"));
  PairList& P = s.pairs_;
  P.resize(np);
  P.a = f.get_n<std::uint32_t>("pairs_a", np);
  P.b = f.get_n<std::uint32_t>("pairs_b", np);
  P.fs = f.get_vec3("pairs_fs", np);
  P.fn = f.get_n<double>("pairs_fn", np);
  P.flags = f.get_n<std::uint8_t>("pairs_flags", np);
  P.extra = f.get_n<double>("pairs_extra", np * static_cast<std::size_t>(P.extra_stride()));
  P.adj_start = f.get_n<std::uint32_t>("pairs_adj_start", n + 1);
  P.adj_pair = f.get_n<std::uint32_t>("pairs_adj_pair", 2 * np);
  for (std::size_t p = 0; p < np; ++p)
    if (P.a[p] >= n || P.b[p] >= n) f.fail("pair " + std::to_string(p) + " refers to a missing ball");
  const auto nw = static_cast<std::size_t>(f.get_scalar<std::int64_t>("wc_n"));
  WallContacts& wc = s.wall_contacts_;
  wc.resize(nw);
  wc.start = f.get_n<std::uint32_t>("wc_start", n + 1);
  wc.ball = f.get_n<std::uint32_t>("wc_ball", nw);
  wc.wall = f.get_n<std::uint32_t>("wc_wall", nw);
  wc.tri = f.get_n<std::int32_t>("wc_tri", nw);
  wc.fs = f.get_vec3("wc_fs", nw);
  wc.touching = f.get_n<std::uint8_t>("wc_touching", nw);
  wc.force = f.get_vec3("wc_force", nw);
  wc.point = f.get_vec3("wc_point", nw);
  wc.feature = f.get_n<std::uint32_t>("wc_feature", nw);
  wc.overlap = f.get_n<double>("wc_overlap", nw);
  const auto nwalls = static_cast<std::size_t>(f.get_scalar<std::int64_t>("walls_n"));
  std::vector<Wall> walls(nwalls);
  std::vector<std::vector<Vec3>> refs(nwalls);
  for (std::size_t k = 0; k < nwalls; ++k) {
    Wall& w = walls[k];
    const std::string p = "wall" + std::to_string(k) + "_";
    w.name = f.get_string(p + "name");
    w.kind = static_cast<WallKind>(f.get_scalar<std::int32_t>(p + "kind"));
    w.material = unpack(f.get_n<double>(p + "material", kMaterialSize), 0);
    const auto pose = f.get_vec3(p + "pose", 9);
    w.position = pose[0];
    w.velocity = pose[1];
    w.angular_velocity = pose[2];
    w.normal_body = pose[3];
    w.force = pose[4];
    w.torque = pose[5];
    w.rotation.col(0) = pose[6];
    w.rotation.col(1) = pose[7];
    w.rotation.col(2) = pose[8];
    w.contacts = static_cast<std::size_t>(f.get_scalar<std::int64_t>(p + "contacts"));
    if (w.kind == WallKind::Mesh) {
      const auto vd = f.get<double>(p + "vertices");
      const auto td = f.get<std::uint32_t>(p + "triangles");
      if (vd.size() % 3 || td.size() % 3) f.fail("wall " + std::to_string(k) + ": mesh arrays are truncated");
      for (std::size_t q = 0; q < vd.size(); q += 3) w.mesh.vertices.emplace_back(vd[q], vd[q + 1], vd[q + 2]);
      for (std::size_t q = 0; q < td.size(); q += 3) w.mesh.triangles.push_back({td[q], td[q + 1], td[q + 2]});
      try {
        w.mesh.build_topology("wall '" + w.name + "'");
      } catch (const std::invalid_argument& e) {
        f.fail(e.what());
      }
      w.update_world_vertices();
      refs[k] = f.get_vec3(p + "ref", w.mesh.vertices.size());
    } else {
      refs[k] = f.get_vec3(p + "ref", 3);
    }
  }
  const auto con = f.get_n<double>("contact", kMaterialSize);
  const auto opt = f.get_n<double>("options", 11);
  auto xref = f.get_vec3("x_ref", n);
  const auto clock = f.get_n<double>("clock", 5);
  const auto counters = f.get_n<std::int64_t>("counters", 3);
  // Everything read: commit.
  s.balls = std::move(b);
  s.walls = std::move(walls);
  s.wall_ref_ = std::move(refs);
  s.contact = unpack(con, 0);
  SystemOptions& o = s.options;
  o.gravity = Vec3(opt[0], opt[1], opt[2]);
  o.dt = opt[3];
  o.dt_safety = opt[4];
  o.skin = opt[5];
  o.local_damping = opt[6];
  o.threads = static_cast<int>(opt[7]);
  o.resort_every = static_cast<int>(opt[8]);
  o.wall_stiffness_cap = opt[9];
  o.max_step_travel = opt[10];
  s.x_ref_ = std::move(xref);
  s.time_ = clock[0];
  s.dt_ = clock[1];
  s.skin_ = clock[2];
  s.range_ = clock[3];
  s.max_disp_ = clock[4];
  s.step_ = counters[0];
  s.rebuilds_ = counters[1];
  s.rebuild_requested_ = counters[2] != 0;
  s.compute_wall_materials();
  s.rebuild_index();
  s.sink_.resize(s.threads(), n);
  s.prepared_ = true;
  s.unstable_ = false;
}

void save_checkpoint(const System& s, const std::string& path) { CheckpointAccess::save(s, path); }
void load_checkpoint(System& s, const std::string& path) { CheckpointAccess::load(s, path); }

}  // namespace tilth::solver
