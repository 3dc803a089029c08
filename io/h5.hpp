// HDF5 results layer (architecture.md "Files people will open").
//
// H5Writer writes one result file atomically: everything goes to a temporary file in the target
// folder, which commit() closes and renames to the final name. Destroying an uncommitted writer
// (an exception mid-write) deletes the temporary. Datasets carry their SI unit as the attribute
// "unit"; intermediate groups are created on demand. Every file records segflow's version, git
// revision and the resolved scene at its root (write_provenance).
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "io/atomic_file.hpp"

namespace segflow::io {

class H5Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class H5Writer {
 public:
  explicit H5Writer(const std::filesystem::path& final_path);
  ~H5Writer();
  H5Writer(const H5Writer&) = delete;
  H5Writer& operator=(const H5Writer&) = delete;

  // dims empty = 1D of data.size(); otherwise the product of dims must equal data.size().
  void write(const std::string& path, const std::vector<double>& data, const std::string& unit,
             std::vector<std::size_t> dims = {});
  void write(const std::string& path, const std::vector<std::int64_t>& data, const std::string& unit,
             std::vector<std::size_t> dims = {});
  void write(const std::string& path, const std::vector<std::string>& data);
  void group(const std::string& path);

  // Attributes on an existing object ("/" for the root).
  void attribute(const std::string& object, const std::string& name, double value);
  void attribute(const std::string& object, const std::string& name, std::int64_t value);
  void attribute(const std::string& object, const std::string& name, const std::string& value);

  void commit();  // close and rename into place; the writer is finished afterwards
  const std::filesystem::path& final_path() const { return tmp_.final_path(); }

 private:
  void need_open(const std::string& what) const;
  TemporaryPath tmp_;
  hid_t file_ = -1;
};

// Root attributes: segflow_version, git_revision, created (UTC), command, and the dataset
// /scene (the resolved scene text).
void write_provenance(H5Writer& w, const std::string& resolved_scene, const std::string& command);

class H5Reader {
 public:
  explicit H5Reader(const std::filesystem::path& path);  // throws H5Error naming the file
  ~H5Reader();
  H5Reader(const H5Reader&) = delete;
  H5Reader& operator=(const H5Reader&) = delete;

  bool exists(const std::string& path) const;
  std::vector<double> doubles(const std::string& path, std::vector<std::size_t>* dims = nullptr) const;
  std::vector<std::int64_t> integers(const std::string& path, std::vector<std::size_t>* dims = nullptr) const;
  std::vector<std::string> strings(const std::string& path) const;
  double attribute_double(const std::string& object, const std::string& name) const;
  std::int64_t attribute_int(const std::string& object, const std::string& name) const;
  std::string attribute_string(const std::string& object, const std::string& name) const;
  bool has_attribute(const std::string& object, const std::string& name) const;
  // Names of the links in a group, in name order (throws H5Error if `group` is not one).
  std::vector<std::string> children(const std::string& group) const;

 private:
  std::string file_name_;
  hid_t file_ = -1;
};

}  // namespace segflow::io
