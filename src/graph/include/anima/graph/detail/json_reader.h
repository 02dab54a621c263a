#pragma once
// Reading JSON descriptions with every error placed by its JSON path ("machines[0].states[2].clip")
// and unknown keys refused: shared by the graph and character file readers (internal; needs
// nlohmann_json, so only the JSON modules include it).
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <string>

#include "anima/core/result.h"

namespace anima::json_detail {

// A JSON value and its path, for errors.
struct Node {
  const nlohmann::json& j;
  std::string path;

  Node at(const char* key) const { return Node{j.at(key), path.empty() ? key : path + "." + key}; }
  Node at(std::size_t i) const { return Node{j.at(i), path + "[" + std::to_string(i) + "]"}; }
  bool has(const char* key) const { return j.contains(key); }
};

struct Reader {
  std::string file;
  Error error;
  bool failed = false;

  bool fail(const Node& n, std::string what) {
    if (!failed) error = make_error(std::move(what), n.path.empty() ? "(top level)" : n.path, file);
    failed = true;
    return false;
  }
  bool object(const Node& n, std::initializer_list<const char*> keys) {
    if (!n.j.is_object()) return fail(n, "expected an object");
    for (auto it = n.j.begin(); it != n.j.end(); ++it) {
      bool known = false;
      for (const char* k : keys) known = known || it.key() == k;
      if (!known) {
        std::string list;
        for (const char* k : keys) list += std::string(list.empty() ? "" : ", ") + k;
        return fail(Node{it.value(), (n.path.empty() ? "" : n.path + ".") + it.key()},
                    "unknown key '" + it.key() + "' (known: " + list + ")");
      }
    }
    return true;
  }
  bool array(const Node& n) { return n.j.is_array() || fail(n, "expected an array"); }
  bool string(const Node& n, const char* key, std::string& out, bool required) {
    if (!n.has(key)) return !required || fail(n, std::string("missing \"") + key + "\"");
    const Node v = n.at(key);
    if (!v.j.is_string()) return fail(v, "expected a string");
    out = v.j.get<std::string>();
    return true;
  }
  bool number(const Node& n, const char* key, float& out) {
    if (!n.has(key)) return true;
    const Node v = n.at(key);
    if (!v.j.is_number()) return fail(v, "expected a number");
    const double d = v.j.get<double>();
    if (!std::isfinite(d) || std::abs(d) > 3.0e38) return fail(v, "the number is out of range");
    out = static_cast<float>(d);
    return true;
  }
  bool count(const Node& n, const char* key, std::uint32_t& out) {
    if (!n.has(key)) return true;
    const Node v = n.at(key);
    if (!v.j.is_number_unsigned() || v.j.get<std::uint64_t>() > 0xFFFFFFFFull) return fail(v, "expected a count (an integer >= 0)");
    out = static_cast<std::uint32_t>(v.j.get<std::uint64_t>());
    return true;
  }
  bool boolean(const Node& n, const char* key, bool& out) {
    if (!n.has(key)) return true;
    const Node v = n.at(key);
    if (!v.j.is_boolean()) return fail(v, "expected true or false");
    out = v.j.get<bool>();
    return true;
  }
};

}  // namespace anima::json_detail
