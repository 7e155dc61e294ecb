#include "hdf5_util.hpp"

namespace tilth::calibration::h5 {

namespace {
// Fixed-length, NUL-padded string type of `n` bytes (at least 1: HDF5 rejects size 0).
Handle string_type(std::size_t n) {
  Handle t(check(H5Tcopy(H5T_C_S1), "H5Tcopy"), H5Tclose);
  H5Tset_size(t.get(), n == 0 ? 1 : n);
  H5Tset_strpad(t.get(), H5T_STR_NULLPAD);
  return t;
}

std::string strip_nuls(std::vector<char> buf) {
  std::size_t n = buf.size();
  while (n > 0 && buf[n - 1] == '\0') --n;
  return std::string(buf.data(), n);
}

// The byte size of a fixed-length string type; `what` ("attribute 'x'") names the object in errors.
std::size_t fixed_string_size(hid_t ftype, const std::string& what) {
  if (H5Tget_class(ftype) != H5T_STRING || H5Tis_variable_str(ftype) > 0)
    throw std::runtime_error(what + " is not a fixed-length string");
  return H5Tget_size(ftype);
}

Handle scalar_space() { return Handle(check(H5Screate(H5S_SCALAR), "H5Screate"), H5Sclose); }

Handle create_attr(hid_t loc, const std::string& name, hid_t file_type, hid_t space) {
  return Handle(check(H5Acreate2(loc, name.c_str(), file_type, space, H5P_DEFAULT, H5P_DEFAULT),
                      "cannot create attribute '" + name + "'"),
                H5Aclose);
}

Handle open_attr(hid_t loc, const std::string& name) {
  return Handle(check(H5Aopen(loc, name.c_str(), H5P_DEFAULT), "missing attribute '" + name + "'"), H5Aclose);
}

// One scalar attribute: `value` in memory as `mem_type`, stored as `file_type`.
void write_scalar_attr(hid_t loc, const std::string& name, hid_t file_type, hid_t mem_type, const void* value) {
  Handle space = scalar_space();
  Handle attr = create_attr(loc, name, file_type, space.get());
  if (H5Awrite(attr.get(), mem_type, value) < 0) throw std::runtime_error("cannot write attribute '" + name + "'");
}

void read_scalar_attr(hid_t loc, const std::string& name, hid_t mem_type, void* value) {
  Handle attr = open_attr(loc, name);
  if (H5Aread(attr.get(), mem_type, value) < 0) throw std::runtime_error("cannot read attribute '" + name + "'");
}
}  // namespace

void write_string_attr(hid_t loc, const std::string& name, const std::string& value) {
  Handle type = string_type(value.size());
  Handle space = scalar_space();
  Handle attr = create_attr(loc, name, type.get(), space.get());
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  if (H5Awrite(attr.get(), type.get(), padded.data()) < 0)
    throw std::runtime_error("cannot write attribute '" + name + "'");
}

std::string read_string_attr(hid_t loc, const std::string& name) {
  Handle attr = open_attr(loc, name);
  Handle ftype(check(H5Aget_type(attr.get()), "attribute '" + name + "' has no type"), H5Tclose);
  const std::size_t n = fixed_string_size(ftype.get(), "attribute '" + name + "'");
  Handle mtype = string_type(n);
  std::vector<char> buf(n, '\0');
  if (H5Aread(attr.get(), mtype.get(), buf.data()) < 0)
    throw std::runtime_error("cannot read attribute '" + name + "'");
  return strip_nuls(std::move(buf));
}

void write_string_dataset(hid_t loc, const std::string& name, const std::string& value) {
  Handle type = string_type(value.size());
  Handle space = scalar_space();
  Handle ds(check(H5Dcreate2(loc, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  "cannot create dataset '" + name + "'"),
            H5Dclose);
  std::string padded = value.empty() ? std::string(1, '\0') : value;
  if (H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, padded.data()) < 0)
    throw std::runtime_error("cannot write dataset '" + name + "'");
}

std::string read_string_dataset(hid_t loc, const std::string& name) {
  Handle ds(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "missing dataset '" + name + "'"), H5Dclose);
  Handle ftype(check(H5Dget_type(ds.get()), "dataset '" + name + "' has no type"), H5Tclose);
  const std::size_t n = fixed_string_size(ftype.get(), "dataset '" + name + "'");
  Handle mtype = string_type(n);
  std::vector<char> buf(n, '\0');
  if (H5Dread(ds.get(), mtype.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
    throw std::runtime_error("cannot read dataset '" + name + "'");
  return strip_nuls(std::move(buf));
}

void write_double_attr(hid_t loc, const std::string& name, const double* values, hsize_t n) {
  Handle space(check(H5Screate_simple(1, &n, nullptr), "H5Screate_simple"), H5Sclose);
  Handle attr = create_attr(loc, name, H5T_IEEE_F64LE, space.get());
  if (H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, values) < 0)
    throw std::runtime_error("cannot write attribute '" + name + "'");
}

std::vector<double> read_double_attr(hid_t loc, const std::string& name) {
  Handle attr = open_attr(loc, name);
  Handle space(check(H5Aget_space(attr.get()), "attribute '" + name + "' has no dataspace"), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) throw std::runtime_error("attribute '" + name + "' has a bad dataspace");
  std::vector<double> v(static_cast<std::size_t>(n));
  if (n > 0 && H5Aread(attr.get(), H5T_NATIVE_DOUBLE, v.data()) < 0)
    throw std::runtime_error("cannot read attribute '" + name + "'");
  return v;
}

void write_int64_attr(hid_t loc, const std::string& name, long long value) {
  write_scalar_attr(loc, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, &value);
}

long long read_int64_attr(hid_t loc, const std::string& name) {
  long long v = 0;
  read_scalar_attr(loc, name, H5T_NATIVE_LLONG, &v);
  return v;
}

void write_uint64_attr(hid_t loc, const std::string& name, unsigned long long value) {
  write_scalar_attr(loc, name, H5T_STD_U64LE, H5T_NATIVE_ULLONG, &value);
}

unsigned long long read_uint64_attr(hid_t loc, const std::string& name) {
  unsigned long long v = 0;
  read_scalar_attr(loc, name, H5T_NATIVE_ULLONG, &v);
  return v;
}

void write_double_dataset(hid_t loc, const std::string& name, const std::vector<double>& values) {
  const hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "H5Screate_simple"), H5Sclose);
  Handle ds(check(H5Dcreate2(loc, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                  "cannot create dataset '" + name + "'"),
            H5Dclose);
  if (n > 0 && H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw std::runtime_error("cannot write dataset '" + name + "'");
}

std::vector<double> read_double_dataset(hid_t loc, const std::string& name) {
  Handle ds(check(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "missing dataset '" + name + "'"), H5Dclose);
  Handle space(check(H5Dget_space(ds.get()), "dataset '" + name + "' has no dataspace"), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n < 0) throw std::runtime_error("dataset '" + name + "' has a bad dataspace");
  std::vector<double> v(static_cast<std::size_t>(n));
  if (n > 0 && H5Dread(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
    throw std::runtime_error("cannot read dataset '" + name + "'");
  return v;
}

namespace {
herr_t collect_attr(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}
herr_t collect_link(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}
}  // namespace

std::vector<std::string> attribute_names(hid_t loc) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Aiterate2(loc, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attr, &names) < 0)
    throw std::runtime_error("cannot list attributes");
  return names;
}

std::vector<std::string> link_names(hid_t group) {
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_link, &names) < 0)
    throw std::runtime_error("cannot list group members");
  return names;
}

std::string escape_name(const std::string& name) {
  std::string out;
  for (char c : name) {
    if (c == '%') out += "%25";
    else if (c == '/') out += "%2F";
    else out += c;
  }
  if (out == ".") out = "%2E";
  return out;
}

std::string unescape_name(const std::string& name) {
  std::string out;
  for (std::size_t i = 0; i < name.size(); ++i) {
    if (name[i] == '%' && i + 2 < name.size()) {
      const std::string code = name.substr(i + 1, 2);
      if (code == "25") { out += '%'; i += 2; continue; }
      if (code == "2F") { out += '/'; i += 2; continue; }
      if (code == "2E") { out += '.'; i += 2; continue; }
    }
    out += name[i];
  }
  return out;
}

}  // namespace tilth::calibration::h5
