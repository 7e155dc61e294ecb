#pragma once
// Small RAII and string helpers over the HDF5 C API, private to the run store.
#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace tilth::calibration::h5 {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  ~Handle() {
    if (id_ >= 0 && close_) close_(id_);
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// Silences HDF5's own error printing for this thread while alive (damaged files are expected
// when reading a store); restores the previous handler even when an exception passes through.
class QuietErrors {
 public:
  QuietErrors() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;
  ~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

// Throws `what` + context when an HDF5 call failed (negative id / status).
inline hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw std::runtime_error(what);
  return id;
}

void write_string_attr(hid_t loc, const std::string& name, const std::string& value);
std::string read_string_attr(hid_t loc, const std::string& name);
void write_string_dataset(hid_t loc, const std::string& name, const std::string& value);
std::string read_string_dataset(hid_t loc, const std::string& name);
void write_double_attr(hid_t loc, const std::string& name, const double* values, hsize_t n);
std::vector<double> read_double_attr(hid_t loc, const std::string& name);
void write_int64_attr(hid_t loc, const std::string& name, long long value);
long long read_int64_attr(hid_t loc, const std::string& name);
void write_uint64_attr(hid_t loc, const std::string& name, unsigned long long value);
unsigned long long read_uint64_attr(hid_t loc, const std::string& name);
void write_double_dataset(hid_t loc, const std::string& name, const std::vector<double>& values);
std::vector<double> read_double_dataset(hid_t loc, const std::string& name);
std::vector<std::string> attribute_names(hid_t loc);
std::vector<std::string> link_names(hid_t group);

// HDF5 link names may not contain '/' and may not be "."; escape '%' and '/' as %25 and %2F.
std::string escape_name(const std::string& name);
std::string unescape_name(const std::string& name);

}  // namespace tilth::calibration::h5
