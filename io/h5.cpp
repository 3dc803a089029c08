#include "io/h5.hpp"

#include <chrono>
#include <ctime>
#include <numeric>

#include "io/version.hpp"

namespace segflow::io {

namespace {

// Owns one HDF5 identifier; closes it with the matching H5?close.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

void silence_hdf5_once() {
  static const bool done = [] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become exceptions here, not stderr dumps
    return true;
  }();
  (void)done;
}

void check(herr_t status, const std::string& what) {
  if (status < 0) throw H5Error(what);
}

std::vector<hsize_t> shape(std::size_t n, const std::vector<std::size_t>& dims, const std::string& path) {
  if (dims.empty()) return {static_cast<hsize_t>(n)};
  const std::size_t total = std::accumulate(dims.begin(), dims.end(), std::size_t{1}, std::multiplies<>());
  if (total != n)
    throw H5Error("dataset " + path + ": " + std::to_string(n) + " values do not fill the given shape");
  return std::vector<hsize_t>(dims.begin(), dims.end());
}

Handle link_props() {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_create_intermediate_group(lcpl.get(), 1);
  return lcpl;
}

void write_numeric(hid_t file, const std::string& path, const void* data, std::size_t n,
                   const std::vector<std::size_t>& dims, hid_t mem_type, hid_t file_type,
                   const std::string& unit) {
  const std::vector<hsize_t> sh = shape(n, dims, path);
  Handle space(H5Screate_simple(static_cast<int>(sh.size()), sh.data(), nullptr), H5Sclose);
  Handle lcpl = link_props();
  Handle ds(H5Dcreate2(file, path.c_str(), file_type, space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose);
  if (!ds.ok()) throw H5Error("cannot create dataset " + path);
  if (n > 0) check(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "cannot write " + path);
  Handle scalar(H5Screate(H5S_SCALAR), H5Sclose);
  Handle str(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(str.get(), unit.size() + 1);
  Handle attr(H5Acreate2(ds.get(), "unit", str.get(), scalar.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  check(H5Awrite(attr.get(), str.get(), unit.c_str()), "cannot write unit of " + path);
}

template <class T>
void write_attr(hid_t file, const std::string& object, const std::string& name, hid_t type, const T* value) {
  Handle obj(H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.ok()) throw H5Error("no object " + object + " for attribute " + name);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle scalar(H5Screate(H5S_SCALAR), H5Sclose);
  Handle attr(H5Acreate2(obj.get(), name.c_str(), type, scalar.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!attr.ok()) throw H5Error("cannot create attribute " + object + "@" + name);
  check(H5Awrite(attr.get(), type, value), "cannot write attribute " + object + "@" + name);
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace

H5Writer::H5Writer(const std::filesystem::path& final_path) : tmp_(final_path) {
  silence_hdf5_once();
  file_ = H5Fcreate(tmp_.path().c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  if (file_ < 0) throw H5Error("cannot create " + tmp_.path().string() + " (is the folder writable?)");
}

H5Writer::~H5Writer() {
  if (file_ >= 0) H5Fclose(file_);  // uncommitted: TemporaryPath removes the file
}

void H5Writer::need_open(const std::string& what) const {
  if (file_ < 0) throw H5Error(what + ": " + final_path().string() + " is already committed");
}

void H5Writer::write(const std::string& path, const std::vector<double>& data, const std::string& unit,
                     std::vector<std::size_t> dims) {
  need_open(path);
  write_numeric(file_, path, data.data(), data.size(), dims, H5T_NATIVE_DOUBLE, H5T_IEEE_F64LE, unit);
}

void H5Writer::write(const std::string& path, const std::vector<std::int64_t>& data, const std::string& unit,
                     std::vector<std::size_t> dims) {
  need_open(path);
  write_numeric(file_, path, data.data(), data.size(), dims, H5T_NATIVE_INT64, H5T_STD_I64LE, unit);
}

void H5Writer::write(const std::string& path, const std::vector<std::string>& data) {
  need_open(path);
  std::vector<const char*> ptrs;
  for (const std::string& s : data) ptrs.push_back(s.c_str());
  const hsize_t n = data.size();
  Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  Handle lcpl = link_props();
  Handle ds(H5Dcreate2(file_, path.c_str(), type.get(), space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
            H5Dclose);
  if (!ds.ok()) throw H5Error("cannot create dataset " + path);
  if (n > 0) check(H5Dwrite(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()), "cannot write " + path);
}

void H5Writer::group(const std::string& path) {
  need_open(path);
  Handle lcpl = link_props();
  Handle g(H5Gcreate2(file_, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.ok()) throw H5Error("cannot create group " + path);
}

void H5Writer::attribute(const std::string& object, const std::string& name, double value) {
  need_open(name);
  write_attr(file_, object, name, H5T_NATIVE_DOUBLE, &value);
}

void H5Writer::attribute(const std::string& object, const std::string& name, std::int64_t value) {
  need_open(name);
  write_attr(file_, object, name, H5T_NATIVE_INT64, &value);
}

void H5Writer::attribute(const std::string& object, const std::string& name, const std::string& value) {
  need_open(name);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), value.size() + 1);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  write_attr(file_, object, name, type.get(), value.c_str());
}

void H5Writer::commit() {
  need_open("commit");
  check(H5Fflush(file_, H5F_SCOPE_GLOBAL), "cannot flush " + tmp_.path().string());
  const herr_t st = H5Fclose(file_);
  file_ = -1;
  check(st, "cannot close " + tmp_.path().string());
  tmp_.rename_into_place();
}

void write_provenance(H5Writer& w, const std::string& resolved_scene, const std::string& command) {
  w.attribute("/", "segflow_version", std::string(version()));
  w.attribute("/", "git_revision", std::string(git_revision()));
  w.attribute("/", "created_utc", utc_now());
  w.attribute("/", "command", command);
  w.attribute("/", "scene", resolved_scene);
}

H5Reader::H5Reader(const std::filesystem::path& path) : file_name_(path.string()) {
  silence_hdf5_once();
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw H5Error(file_name_ + ": not a readable HDF5 file");
  file_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (file_ < 0) throw H5Error(file_name_ + ": cannot open as HDF5");
}

H5Reader::~H5Reader() {
  if (file_ >= 0) H5Fclose(file_);
}

bool H5Reader::exists(const std::string& path) const {
  // Check each link on the way down: H5Lexists fails on a missing intermediate group.
  std::size_t pos = 0;
  while ((pos = path.find('/', pos + 1)) != std::string::npos)
    if (H5Lexists(file_, path.substr(0, pos).c_str(), H5P_DEFAULT) <= 0) return false;
  return H5Lexists(file_, path.c_str(), H5P_DEFAULT) > 0;
}

namespace {

// The element count a dataset's dataspace claims, refused when it cannot be true: every element
// takes at least one byte of the file, so a count above the file's size is a corrupt header (and
// reading it would allocate and fill that much memory).
std::size_t checked_count(hid_t file, hid_t space, const std::string& fname, const std::string& path) {
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 0) throw H5Error(fname + ": cannot read the shape of " + path);
  std::vector<hsize_t> sh(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(space, sh.data(), nullptr);
  hsize_t file_bytes = 0;
  if (H5Fget_filesize(file, &file_bytes) < 0) throw H5Error(fname + ": cannot read its size");
  long double n = 1.0L;
  for (hsize_t d : sh) n *= static_cast<long double>(d);
  if (n > static_cast<long double>(file_bytes))
    throw H5Error(fname + ": dataset " + path + " claims " + std::to_string(static_cast<double>(n)) +
                  " elements in a file of " + std::to_string(file_bytes) + " bytes (a corrupt file)");
  return static_cast<std::size_t>(n);
}

template <class T>
std::vector<T> read_numeric(hid_t file, const std::string& fname, const std::string& path, hid_t mem_type,
                            H5T_class_t cls, std::vector<std::size_t>* dims) {
  Handle ds(H5Dopen2(file, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) throw H5Error(fname + ": no dataset " + path);
  Handle ftype(H5Dget_type(ds.get()), H5Tclose);
  if (H5Tget_class(ftype.get()) != cls) throw H5Error(fname + ": dataset " + path + " has an unexpected type");
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const std::size_t n = checked_count(file, space.get(), fname, path);
  std::vector<hsize_t> sh(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
  H5Sget_simple_extent_dims(space.get(), sh.data(), nullptr);
  std::vector<T> out(n);
  if (n > 0) check(H5Dread(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()),
                   fname + ": cannot read " + path);
  if (dims) dims->assign(sh.begin(), sh.end());
  return out;
}

}  // namespace

std::vector<double> H5Reader::doubles(const std::string& path, std::vector<std::size_t>* dims) const {
  return read_numeric<double>(file_, file_name_, path, H5T_NATIVE_DOUBLE, H5T_FLOAT, dims);
}

std::vector<std::int64_t> H5Reader::integers(const std::string& path, std::vector<std::size_t>* dims) const {
  return read_numeric<std::int64_t>(file_, file_name_, path, H5T_NATIVE_INT64, H5T_INTEGER, dims);
}

std::vector<std::string> H5Reader::strings(const std::string& path) const {
  Handle ds(H5Dopen2(file_, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!ds.ok()) throw H5Error(file_name_ + ": no dataset " + path);
  Handle space(H5Dget_space(ds.get()), H5Sclose);
  const std::size_t n = checked_count(file_, space.get(), file_name_, path);
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  std::vector<char*> ptrs(n, nullptr);
  std::vector<std::string> out;
  if (n > 0) {
    // The strings live in the file: together they cannot be longer than it (a corrupt heap
    // reference would otherwise have the library allocate and clear that much).
    hsize_t text_bytes = 0, file_bytes = 0;
    if (H5Dvlen_get_buf_size(ds.get(), type.get(), space.get(), &text_bytes) < 0 ||
        H5Fget_filesize(file_, &file_bytes) < 0 || text_bytes > file_bytes)
      throw H5Error(file_name_ + ": the strings of " + path + " do not fit in the file (a corrupt file)");
    check(H5Dread(ds.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()), file_name_ + ": cannot read " + path);
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, ptrs.data());
  }
  return out;
}

namespace {

Handle open_attr(hid_t file, const std::string& fname, const std::string& object, const std::string& name) {
  Handle obj(H5Oopen(file, object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!obj.ok()) throw H5Error(fname + ": no object " + object);
  hid_t a = H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT);
  if (a < 0) throw H5Error(fname + ": no attribute " + object + "@" + name);
  return Handle(a, H5Aclose);
}

}  // namespace

double H5Reader::attribute_double(const std::string& object, const std::string& name) const {
  Handle a = open_attr(file_, file_name_, object, name);
  double v = 0.0;
  check(H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v), file_name_ + ": cannot read " + object + "@" + name);
  return v;
}

std::int64_t H5Reader::attribute_int(const std::string& object, const std::string& name) const {
  Handle a = open_attr(file_, file_name_, object, name);
  std::int64_t v = 0;
  check(H5Aread(a.get(), H5T_NATIVE_INT64, &v), file_name_ + ": cannot read " + object + "@" + name);
  return v;
}

std::string H5Reader::attribute_string(const std::string& object, const std::string& name) const {
  Handle a = open_attr(file_, file_name_, object, name);
  Handle ftype(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(ftype.get()) != H5T_STRING) throw H5Error(file_name_ + ": " + object + "@" + name + " is not a string");
  if (H5Tis_variable_str(ftype.get()) > 0) {
    char* p = nullptr;
    Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mt.get(), H5T_VARIABLE);
    check(H5Aread(a.get(), mt.get(), &p), file_name_ + ": cannot read " + object + "@" + name);
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const std::size_t size = H5Tget_size(ftype.get());
  std::string s(size, '\0');
  check(H5Aread(a.get(), ftype.get(), s.data()), file_name_ + ": cannot read " + object + "@" + name);
  const auto nul = s.find('\0');
  if (nul != std::string::npos) s.resize(nul);
  return s;
}

bool H5Reader::has_attribute(const std::string& object, const std::string& name) const {
  if (object != "/" && !exists(object)) return false;
  return H5Aexists_by_name(file_, object.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

namespace {

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->emplace_back(name);
  return 0;
}

}  // namespace

std::vector<std::string> H5Reader::children(const std::string& group) const {
  Handle g(H5Gopen2(file_, group.c_str(), H5P_DEFAULT), H5Gclose);
  if (!g.ok()) throw H5Error(file_name_ + ": no group " + group);
  std::vector<std::string> names;
  hsize_t idx = 0;
  check(H5Literate(g.get(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names),
        file_name_ + ": cannot list " + group);
  return names;
}

}  // namespace segflow::io
