#include "dem/checkpoint.hpp"

#include <cstdint>
#include <limits>
#include <set>
#include <sstream>
#include <type_traits>
#include <vector>

#include "io/h5.hpp"

namespace segflow::dem {

namespace {

constexpr const char* kFormat = "segflow dem checkpoint 5";  // 5: the species drive counts its visits

// The first line where two scene texts differ, with its table, for the refusal message.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream ia(a), ib(b);
  std::string la, lb, table;
  while (true) {
    const bool ga = static_cast<bool>(std::getline(ia, la)), gb = static_cast<bool>(std::getline(ib, lb));
    if (!ga && !gb) return "";
    if (ga && gb && la == lb) {
      if (!la.empty() && la[0] == '[') table = la + " ";
      continue;
    }
    return "checkpoint has " + (ga ? "\"" + table + la + "\"" : "nothing more") + ", this scene has " +
           (gb ? "\"" + table + lb + "\"" : "nothing more");
  }
}

// The archive System::persist and ShearCell::persist write through: arrays become datasets,
// scalars attributes of their group (integers, flags and enums as 64-bit integers).
class WriteArchive {
 public:
  static constexpr bool reading = false;
  explicit WriteArchive(io::H5Writer& w) : w_(w) {}
  void values(const std::string& path, std::vector<double>& v, const char* unit) {
    w_.write(path, v, unit);
    note_parents(path);
  }
  template <class T>
  void values(const std::string& path, std::vector<T>& v, const char* unit = "1") {
    w_.write(path, std::vector<std::int64_t>(v.begin(), v.end()), unit);
    note_parents(path);
  }
  template <class T>
  void scalar(const char* group, const char* name, T& v) {
    if (groups_.insert(group).second) w_.group(group);
    if constexpr (std::is_floating_point_v<T>) w_.attribute(group, name, static_cast<double>(v));
    else w_.attribute(group, name, static_cast<std::int64_t>(v));
  }
  void require(bool, const std::string&) {}

 private:
  // A dataset's groups are made with it; a scalar's group is made on its first attribute.
  void note_parents(const std::string& path) {
    for (std::size_t k = path.find('/', 1); k != std::string::npos; k = path.find('/', k + 1))
      groups_.insert(path.substr(0, k));
  }
  io::H5Writer& w_;
  std::set<std::string> groups_;
};

// The archive that assigns every member from the file; require() refuses an inconsistent file
// with its name.
class ReadArchive {
 public:
  static constexpr bool reading = true;
  ReadArchive(const io::H5Reader& r, std::string file) : r_(r), file_(std::move(file)) {}
  void values(const std::string& path, std::vector<double>& v, const char*) { v = r_.doubles(path); }
  template <class T>
  void values(const std::string& path, std::vector<T>& v, const char* = "1") {
    const std::vector<std::int64_t> wide = r_.integers(path);
    v.resize(wide.size());
    for (std::size_t k = 0; k < wide.size(); ++k) {
      if (wide[k] < static_cast<std::int64_t>(std::numeric_limits<T>::min()) ||
          wide[k] > static_cast<std::int64_t>(std::numeric_limits<T>::max()))
        throw std::runtime_error(file_ + ": " + path + " holds " + std::to_string(wide[k]) + ", out of range");
      v[k] = static_cast<T>(wide[k]);
    }
  }
  template <class T>
  void scalar(const char* group, const char* name, T& v) {
    if constexpr (std::is_floating_point_v<T>) v = static_cast<T>(r_.attribute_double(group, name));
    else if constexpr (std::is_same_v<T, bool>) v = r_.attribute_int(group, name) != 0;
    else v = static_cast<T>(r_.attribute_int(group, name));
  }
  void require(bool ok, const std::string& what) const {
    if (!ok) throw std::runtime_error(file_ + ": " + what);
  }

 private:
  const io::H5Reader& r_;
  std::string file_;
};

}  // namespace

void write_checkpoint(const std::filesystem::path& file, ShearCell& cell, const CheckpointInfo& info) {
  System& s = cell.system();
  s.synchronize();  // an accelerated run: bring the host copy up to date first
  io::H5Writer w(file);
  w.write("/identity", std::vector<std::string>{info.identity});
  w.attribute("/", "format", std::string(kFormat));
  w.attribute("/", "threads", static_cast<std::int64_t>(info.threads));
  w.attribute("/", "wall_seconds", info.wall_seconds);
  w.attribute("/", "device", info.device);
  w.attribute("/", "particles", static_cast<std::int64_t>(s.size()));
  WriteArchive archive(w);
  cell.persist(archive);
  w.commit();
}

CheckpointInfo read_checkpoint(const std::filesystem::path& file, ShearCell& cell, const std::string& identity) {
  io::H5Reader r(file);
  const std::string name = file.string();
  std::string format;
  try {
    format = r.attribute_string("/", "format");
  } catch (const std::exception&) {
  }
  if (format != kFormat) throw std::runtime_error(name + ": not a segflow DEM checkpoint (format \"" + format + "\")");
  CheckpointInfo info;
  const auto ids = r.strings("/identity");
  info.identity = ids.empty() ? "" : ids[0];
  if (info.identity != identity)
    throw CheckpointMismatch(name + " was written for a different scene: " + first_difference(info.identity, identity));
  info.threads = static_cast<int>(r.attribute_int("/", "threads"));
  info.wall_seconds = r.attribute_double("/", "wall_seconds");
  info.device = r.attribute_string("/", "device");
  const System& s = cell.system();
  if (s.accelerated()) throw std::logic_error("read_checkpoint: restore before attaching an accelerator");
  const auto n = static_cast<std::size_t>(r.attribute_int("/", "particles"));
  if (n != s.size())
    throw CheckpointMismatch(name + " holds " + std::to_string(n) + " particles, this scene's bed " +
                             std::to_string(s.size()));
  ReadArchive archive(r, name);
  cell.persist(archive);
  return info;
}

}  // namespace segflow::dem
