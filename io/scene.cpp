#include "io/scene.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <toml++/toml.h>

namespace segflow::io {

namespace {

bool is_alternative(const KeySpec& k, const std::string& path) {
  return std::find(k.alternatives.begin(), k.alternatives.end(), path) != k.alternatives.end();
}

const char* type_name(KeyType t) {
  switch (t) {
    case KeyType::real: return "a number";
    case KeyType::integer: return "an integer";
    case KeyType::string: return "a string";
    case KeyType::boolean: return "true or false";
    case KeyType::string_list: return "a list of strings";
    case KeyType::real_list: return "a list of numbers";
  }
  return "?";
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] != b[j - 1])});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

std::string leaf(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

std::string format_real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";  // stays a TOML float
  return s;
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    out += ch;
  }
  return out + "\"";
}

std::string allowed_text(const KeySpec& k) {
  std::ostringstream o;
  if (!k.choices.empty()) {
    o << "one of";
    for (std::size_t i = 0; i < k.choices.size(); ++i) o << (i ? ", " : " ") << quote(k.choices[i]);
    return o.str();
  }
  if (k.type == KeyType::real || k.type == KeyType::integer || k.type == KeyType::real_list) {
    o << type_name(k.type);
    if (k.type == KeyType::real_list) o << (k.unique_items ? ", distinct," : "") << " each";
    if (k.min && k.max)
      o << " in " << (k.min_open ? "(" : "[") << format_real(*k.min) << ", " << format_real(*k.max)
        << (k.max_open ? ")" : "]");
    else if (k.min)
      o << (k.min_open ? " > " : " >= ") << format_real(*k.min);
    else if (k.max)
      o << (k.max_open ? " < " : " <= ") << format_real(*k.max);
    else if (k.type == KeyType::real)
      o << " (finite)";
    return o.str();
  }
  return type_name(k.type);
}

std::string where(const std::string& file, int line) {
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

std::string node_text(const toml::node& n) {
  std::ostringstream o;
  if (auto s = n.as_string()) return quote(s->get());
  if (n.is_table()) return "a table";
  if (n.is_array()) {
    o << "[";
    bool first = true;
    for (const toml::node& item : *n.as_array()) {
      o << (first ? "" : ", ") << node_text(item);
      first = false;
    }
    o << "]";
    return o.str();
  }
  if (auto f = n.as_floating_point()) return format_real(f->get());
  if (auto i = n.as_integer()) return std::to_string(i->get());
  if (auto b = n.as_boolean()) return b->get() ? "true" : "false";
  return "a date/time";
}

struct Loader {
  const Schema& schema;
  const std::string& file;
  Scene& scene;
  std::map<std::string, Value>& values;
  std::map<std::string, std::string>& origins;
  // Keys set by base scenes this layer builds on: a key it sets replaces theirs, and so does its
  // alternative (a base's kappa gives way to the scene's own stiffness). Null: no layering.
  std::set<std::string>* inherited = nullptr;
  std::set<std::string>* set_here = nullptr;  // records the keys this layer sets
  bool is_override = false;                    // a --set item: it may not name a base

  [[noreturn]] void fail(int line, const std::string& msg) const {
    throw SceneError(where(file, line) + ": " + msg);
  }

  void bad_value(const KeySpec& k, const toml::node& n, int line, const std::string& why = "") const {
    fail(line, "key '" + k.path + "' = " + node_text(n) + (why.empty() ? "" : " " + why) +
                   "; allowed: " + allowed_text(k) + (k.unit.empty() ? "" : " [" + k.unit + "]") +
                   (k.help.empty() ? "" : " (" + k.help + ")"));
  }

  void check_range(const KeySpec& k, double v, const toml::node& n, int line) const {
    if (!std::isfinite(v)) bad_value(k, n, line, "is not a finite number");
    const bool below = k.min && (k.min_open ? !(v > *k.min) : !(v >= *k.min));
    const bool above = k.max && (k.max_open ? !(v < *k.max) : !(v <= *k.max));
    if (below || above) bad_value(k, n, line, "is out of range");
  }

  Value convert(const KeySpec& k, const toml::node& n, int line) const {
    switch (k.type) {
      case KeyType::real: {
        double v = 0.0;
        if (auto f = n.as_floating_point()) v = f->get();
        else if (auto i = n.as_integer()) v = static_cast<double>(i->get());
        else bad_value(k, n, line, "has the wrong type");
        check_range(k, v, n, line);
        return v;
      }
      case KeyType::integer: {
        auto i = n.as_integer();
        if (!i) bad_value(k, n, line, "has the wrong type");
        check_range(k, static_cast<double>(i->get()), n, line);
        return i->get();
      }
      case KeyType::string: {
        auto s = n.as_string();
        if (!s) bad_value(k, n, line, "has the wrong type");
        if (!k.choices.empty() &&
            std::find(k.choices.begin(), k.choices.end(), s->get()) == k.choices.end())
          bad_value(k, n, line, "is not a known choice");
        return s->get();
      }
      case KeyType::boolean: {
        auto b = n.as_boolean();
        if (!b) bad_value(k, n, line, "has the wrong type");
        return b->get();
      }
      case KeyType::string_list: {
        auto arr = n.as_array();
        if (!arr) bad_value(k, n, line, "has the wrong type");
        std::vector<std::string> items;
        for (const toml::node& item : *arr) {
          auto s = item.as_string();
          if (!s) bad_value(k, n, line, "holds a non-string item");
          if (!k.choices.empty() &&
              std::find(k.choices.begin(), k.choices.end(), s->get()) == k.choices.end())
            bad_value(k, n, line, "holds the unknown item " + quote(s->get()));
          if (k.unique_items && std::find(items.begin(), items.end(), s->get()) != items.end())
            bad_value(k, n, line, "repeats " + quote(s->get()));
          items.push_back(s->get());
        }
        if (items.size() < k.min_items)
          bad_value(k, n, line, "needs at least " + std::to_string(k.min_items) + " item(s)");
        return items;
      }
      case KeyType::real_list: {
        auto arr = n.as_array();
        if (!arr) bad_value(k, n, line, "has the wrong type");
        std::vector<double> items;
        for (const toml::node& item : *arr) {
          double v = 0.0;
          if (auto f = item.as_floating_point()) v = f->get();
          else if (auto i = item.as_integer()) v = static_cast<double>(i->get());
          else bad_value(k, n, line, "holds a non-number item");
          check_range(k, v, n, line);
          if (k.unique_items && std::find(items.begin(), items.end(), v) != items.end())
            bad_value(k, n, line, "repeats " + format_real(v));
          items.push_back(v);
        }
        if (items.size() < k.min_items)
          bad_value(k, n, line, "needs at least " + std::to_string(k.min_items) + " item(s)");
        return items;
      }
    }
    fail(line, "internal: unhandled key type");
  }

  void walk(const toml::table& table, const std::string& prefix) {
    for (const auto& [key, node] : table) {
      const std::string path = prefix.empty() ? std::string(key.str()) : prefix + "." + std::string(key.str());
      const int line = static_cast<int>(node.source().begin.line);
      if (prefix.empty() && key.str() == "base") {
        if (is_override) fail(line, "'base' names the scene a file builds on; it cannot be set with --set");
        continue;  // read by load_base_layers()
      }
      if (const KeySpec* spec = schema.find(path)) {
        values[path] = convert(*spec, node, line);
        origins[path] = where(file, line);
        if (set_here) set_here->insert(path);
        if (inherited) {
          inherited->erase(path);
          for (const KeySpec& k : schema.keys()) {
            const bool paired = is_alternative(*spec, k.path) || is_alternative(k, path);
            if (paired && inherited->erase(k.path)) {
              values.erase(k.path);
              origins.erase(k.path);
            }
          }
        }
      } else if (schema.is_table(path)) {
        if (!node.is_table())
          fail(line, "'" + path + "' must be a table ([" + path + "]), not a value");
        walk(*node.as_table(), path);
      } else {
        const std::string hint = schema.suggest(path);
        fail(line, "unknown key '" + path + "'" +
                       (hint.empty() ? "" : "; did you mean '" + hint + "'?") +
                       " (segflow scene keys lists every key)");
      }
    }
  }
};

}  // namespace

std::string format_value(const Value& v) {
  struct V {
    std::string operator()(double d) const { return format_real(d); }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(const std::string& s) const { return quote(s); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::vector<std::string>& l) const {
      std::string o = "[";
      for (std::size_t i = 0; i < l.size(); ++i) o += (i ? ", " : "") + quote(l[i]);
      return o + "]";
    }
    std::string operator()(const std::vector<double>& l) const {
      std::string o = "[";
      for (std::size_t i = 0; i < l.size(); ++i) o += (i ? ", " : "") + format_real(l[i]);
      return o + "]";
    }
  };
  return std::visit(V{}, v);
}

Schema::Schema(std::string name, std::vector<KeySpec> keys) : name_(std::move(name)), keys_(std::move(keys)) {}

const KeySpec* Schema::find(const std::string& path) const {
  for (const KeySpec& k : keys_)
    if (k.path == path) return &k;
  return nullptr;
}

bool same_quantity(const Schema& schema, const std::string& a, const std::string& b) {
  if (a == b) return true;
  const KeySpec* ka = schema.find(a);
  const KeySpec* kb = schema.find(b);
  return (ka && is_alternative(*ka, b)) || (kb && is_alternative(*kb, a));
}

bool Schema::is_table(const std::string& path) const {
  const std::string pre = path + ".";
  for (const KeySpec& k : keys_)
    if (k.path.compare(0, pre.size(), pre) == 0) return true;
  return false;
}

std::string Schema::suggest(const std::string& path) const {
  std::string best;
  std::size_t best_d = std::string::npos;
  auto consider = [&](const std::string& cand, std::size_t d) {
    if (d < best_d) {
      best_d = d;
      best = cand;
    }
  };
  for (const KeySpec& k : keys_) {
    consider(k.path, edit_distance(path, k.path));
    consider(k.path, edit_distance(leaf(path), leaf(k.path)));  // right key, wrong table
    const auto dot = k.path.find('.');
    if (dot != std::string::npos) consider(k.path.substr(0, dot), edit_distance(path, k.path.substr(0, dot)));
  }
  const std::size_t limit = std::max<std::size_t>(2, leaf(path).size() / 3);
  return best_d <= limit ? best : "";
}

const Value& Scene::get(const std::string& path, KeyType t) const {
  const KeySpec* k = schema_ ? schema_->find(path) : nullptr;
  if (!k || k->type != t) throw std::logic_error("scene key '" + path + "' is not in the schema as " + type_name(t));
  auto it = values_.find(path);
  if (it == values_.end()) throw std::logic_error("optional scene key '" + path + "' is absent");
  return it->second;
}

double Scene::real(const std::string& p) const { return std::get<double>(get(p, KeyType::real)); }
std::int64_t Scene::integer(const std::string& p) const { return std::get<std::int64_t>(get(p, KeyType::integer)); }
const std::string& Scene::string(const std::string& p) const { return std::get<std::string>(get(p, KeyType::string)); }
bool Scene::boolean(const std::string& p) const { return std::get<bool>(get(p, KeyType::boolean)); }
const std::vector<std::string>& Scene::string_list(const std::string& p) const {
  return std::get<std::vector<std::string>>(get(p, KeyType::string_list));
}
const std::vector<double>& Scene::real_list(const std::string& p) const {
  return std::get<std::vector<double>>(get(p, KeyType::real_list));
}
bool Scene::has(const std::string& p) const { return values_.count(p) > 0; }
std::string Scene::origin_of(const std::string& p) const {
  auto it = origins_.find(p);
  return it == origins_.end() ? file_ : it->second;
}

SceneError Scene::error(const std::string& path, const std::string& what) const {
  return SceneError(origin_of(path) + ": key '" + path + "': " + what);
}

std::string Scene::resolved_toml() const {
  std::ostringstream o;
  o << "# resolved " << schema_->name() << " (every key, defaults filled in) from " << file_ << "\n";
  std::string table;
  for (const KeySpec& k : schema_->keys()) {
    auto it = values_.find(k.path);
    if (it == values_.end()) continue;
    const auto dot = k.path.rfind('.');
    const std::string t = dot == std::string::npos ? "" : k.path.substr(0, dot);
    if (t != table) {
      o << "\n[" << t << "]\n";
      table = t;
    }
    o << leaf(k.path) << " = " << format_value(it->second);
    if (!k.unit.empty() || !k.help.empty())
      o << "  # " << (k.unit.empty() ? "" : "[" + k.unit + "] ") << k.help;
    o << "\n";
  }
  return o.str();
}

namespace {

toml::table parse_toml(const std::string& text, const std::string& file) {
  if (text.find('\0') != std::string::npos)
    throw SceneError(file + ": not a text file (it contains NUL bytes); a scene is a TOML text file");
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw SceneError(where(file, static_cast<int>(e.source().begin.line)) +
                     ": malformed TOML: " + std::string(e.description()));
  }
}

// "table.key=value" as a one-line TOML document (dotted keys are TOML); a bare word is quoted.
toml::table parse_override(const std::string& item, const std::string& label) {
  const auto eq = item.find('=');
  if (eq == std::string::npos || eq == 0)
    throw SceneError(label + ": expected KEY=VALUE, e.g. mixture.size_ratio=3");
  const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
  try {
    return toml::parse(key + " = " + value, label);
  } catch (const toml::parse_error&) {
    return parse_toml(key + " = " + quote(value), label);
  }
}

}  // namespace

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path + ": cannot open the scene file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// `base = "other.toml"` at the top of a scene: that scene (path relative to this file) is read
// first, and this file's keys go on top of it, so a sweep names the shear cell it builds on
// instead of repeating it. Bases may have bases; a chain longer than 8 is taken for a cycle.
void load_base_layers(const toml::table& doc, const std::string& file, const Schema& schema, Scene& scene,
                      std::map<std::string, Value>& values, std::map<std::string, std::string>& origins,
                      std::set<std::string>& inherited, int depth) {
  const toml::node* b = doc.get("base");
  if (!b) return;
  const int line = static_cast<int>(b->source().begin.line);
  if (!b->is_string())
    throw SceneError(where(file, line) + ": key 'base' must be a string: the scene file this one builds on");
  if (depth >= 8) throw SceneError(where(file, line) + ": key 'base': more than 8 scenes deep (a cycle of bases?)");
  const std::filesystem::path dir = std::filesystem::path(file).parent_path();
  const std::string path = (dir / b->as_string()->get()).string();
  std::string text;
  try {
    text = read_text(path);
  } catch (const SceneError&) {
    throw SceneError(where(file, line) + ": key 'base' = \"" + b->as_string()->get() + "\": cannot open " + path);
  }
  const toml::table base = parse_toml(text, path);
  load_base_layers(base, path, schema, scene, values, origins, inherited, depth + 1);
  std::set<std::string> keys;
  Loader{schema, path, scene, values, origins, &inherited, &keys}.walk(base, "");
  inherited.insert(keys.begin(), keys.end());
}

}  // namespace

Scene load_scene_text(const std::string& text, const std::string& file, const Schema& schema,
                      const std::vector<std::string>& overrides) {
  const toml::table doc = parse_toml(text, file);
  Scene scene;
  scene.schema_ = &schema;
  scene.file_ = file;
  std::set<std::string> inherited, own;
  load_base_layers(doc, file, schema, scene, scene.values_, scene.origins_, inherited, 0);
  Loader{schema, file, scene, scene.values_, scene.origins_, &inherited, &own}.walk(doc, "");
  // the overrides are one more layer on top: --set stiffness on a scene that gives kappa replaces
  // it (two --set of one quantity are refused below, as two keys of one file are)
  inherited.insert(own.begin(), own.end());
  for (const std::string& item : overrides) {
    const std::string label = "--set " + item;
    const toml::table o = parse_override(item, label);
    Loader{schema, label, scene, scene.values_, scene.origins_, &inherited, nullptr, true}.walk(o, "");
  }
  for (const KeySpec& k : schema.keys()) {
    if (!scene.values_.count(k.path)) continue;
    for (const std::string& other : k.alternatives) {
      if (!scene.values_.count(other)) continue;
      throw SceneError(scene.origin_of(k.path) + ": key '" + k.path + "' and key '" + other + "' (" +
                       scene.origin_of(other) + ") set the same quantity; give one of them");
    }
  }
  for (const KeySpec& k : schema.keys()) {
    if (scene.values_.count(k.path)) continue;
    if (std::any_of(k.alternatives.begin(), k.alternatives.end(),
                    [&](const std::string& other) { return scene.values_.count(other) > 0; }))
      continue;
    if (k.default_value) scene.values_[k.path] = *k.default_value;
    else if (!k.optional)
      throw SceneError(file + ": missing required key '" + k.path + "' (" + allowed_text(k) +
                       (k.unit.empty() ? "" : " [" + k.unit + "]") + ": " + k.help + ")");
  }
  return scene;
}

Scene load_scene_file(const std::string& path, const Schema& schema, const std::vector<std::string>& overrides) {
  return load_scene_text(read_text(path), path, schema, overrides);
}

}  // namespace segflow::io
