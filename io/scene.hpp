// Scene files (TOML), validated key by key against a schema.
//
// A schema lists every key a file may hold ("table.key"), its type, unit, range or choices, and
// its default. Loading a file checks every key in it: an unknown key is an error with the nearest
// known key suggested; a wrong type, a non-finite number or an out-of-range value is an error that
// names the file, line, key, value and what is allowed. The loaded Scene holds every schema key
// (defaults filled in) and prints itself back as TOML, which every output file stores.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

namespace segflow::io {

// Bad input. Commands report what() and exit with status 2 before writing anything.
class SceneError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class KeyType { real, integer, string, boolean, string_list, real_list };

using Value = std::variant<double, std::int64_t, std::string, bool, std::vector<std::string>, std::vector<double>>;

struct KeySpec {
  std::string path;  // "mixture.size_ratio"
  KeyType type = KeyType::real;
  std::string unit;  // SI unit, "" when dimensionless
  std::string help;  // one line, written into the resolved scene
  std::optional<Value> default_value;  // none: the key is required (or optional, below)
  bool optional = false;               // may be absent, with no default
  // Ranges for real and integer keys (and each item of a real_list); open ends exclude the bound.
  std::optional<double> min, max;
  bool min_open = false, max_open = false;
  std::vector<std::string> choices;  // allowed strings (string and string_list keys)
  // Other ways to set the same quantity: this key's default applies only when none of them is
  // given, a scene that gives two is refused (naming both keys), and a layer that gives one
  // replaces the others a base scene gave.
  std::vector<std::string> alternatives;
  bool unique_items = true;          // lists: no repeated entries
  std::size_t min_items = 0;         // lists: at least this many entries
};

class Schema {
 public:
  explicit Schema(std::string name, std::vector<KeySpec> keys);
  const std::string& name() const { return name_; }
  const std::vector<KeySpec>& keys() const { return keys_; }
  const KeySpec* find(const std::string& path) const;
  bool is_table(const std::string& path) const;  // some key lives under "path."
  // The known key (or table) nearest to `path` by edit distance, "" when none is close.
  std::string suggest(const std::string& path) const;

 private:
  std::string name_;
  std::vector<KeySpec> keys_;
};

// Whether two keys set one quantity: the same key, or alternatives of each other.
bool same_quantity(const Schema& schema, const std::string& a, const std::string& b);

class Scene {
 public:
  double real(const std::string& path) const;
  std::int64_t integer(const std::string& path) const;
  const std::string& string(const std::string& path) const;
  bool boolean(const std::string& path) const;
  const std::vector<std::string>& string_list(const std::string& path) const;
  const std::vector<double>& real_list(const std::string& path) const;
  bool has(const std::string& path) const;  // false only for an absent optional key
  // "file:line" (or "--set ...") where the key's value came from; the file name for a default.
  std::string origin_of(const std::string& path) const;

  const std::string& file() const { return file_; }
  const Schema& schema() const { return *schema_; }

  // Every key with its resolved value, grouped by table, with unit and help as comments.
  std::string resolved_toml() const;

  // A SceneError for a rule that spans keys, in the same form as the loader's messages.
  SceneError error(const std::string& path, const std::string& what) const;

 private:
  friend Scene load_scene_text(const std::string&, const std::string&, const Schema&,
                               const std::vector<std::string>&);
  const Value& get(const std::string& path, KeyType t) const;
  const Schema* schema_ = nullptr;
  std::string file_;
  std::map<std::string, Value> values_;
  std::map<std::string, std::string> origins_;
};

// Parses and validates. `file` names the source in messages. Each override is "table.key=value"
// (a TOML value; a bare word is taken as a string) and replaces the file's value, validated the
// same way. Throws SceneError.
Scene load_scene_text(const std::string& text, const std::string& file, const Schema& schema,
                      const std::vector<std::string>& overrides = {});
Scene load_scene_file(const std::string& path, const Schema& schema,
                      const std::vector<std::string>& overrides = {});

std::string format_value(const Value& v);

}  // namespace segflow::io
