#pragma once
// The validating walk over a parsed JSON document shared by the scene reader and the camera-path
// reader: a Node knows its path, so every error names the field ("objects[3].material.kd").
#include "json_read.h"

#include <glm/glm.hpp>

#include <cmath>
#include <initializer_list>
#include <limits>
#include <string>
#include <string_view>

namespace texview::json {

// "a.b" from "a" and "b"; "b" from "" and "b".
inline std::string join(const std::string& path, std::string_view key) {
    return path.empty() ? std::string(key) : path + "." + std::string(key);
}
inline std::string index(const std::string& path, std::size_t i) { return path + "[" + std::to_string(i) + "]"; }

struct ReadError {
    std::string path;
    std::string what;
};


[[noreturn]] inline void fail(const std::string& path, std::string what) { throw ReadError{path, std::move(what)}; }

[[noreturn]] inline void failType(const std::string& path, const char* expected, const Json& j) {
    fail(path, std::string("must be ") + expected + ", got " + j.type_name());
}

// A JSON node wrapper that knows its path and which keys were read, so leftovers are unknown keys.
class Node {
public:
    Node(const Json& j, std::string path) : j_(j), path_(std::move(path)) {}

    const Json& json() const { return j_; }
    const std::string& path() const { return path_; }

    void requireObject() const {
        if (!j_.is_object()) failType(path_, "an object", j_);
    }
    // Every key of this object must be one of `allowed`.
    void checkKeys(std::initializer_list<std::string_view> allowed) const {
        for (auto it = j_.begin(); it != j_.end(); ++it) {
            bool known = false;
            for (std::string_view a : allowed) known = known || it.key() == a;
            if (!known) fail(join(path_, it.key()), "unknown key");
        }
    }
    bool has(const char* key) const { return j_.contains(key); }
    Node child(const char* key) const { return Node(j_.at(key), join(path_, key)); }

    double number() const {
        if (!j_.is_number()) failType(path_, "a number", j_);
        const double v = j_.get<double>();
        if (!std::isfinite(v) || std::fabs(v) > double(std::numeric_limits<float>::max()))
            fail(path_, "must be a finite number, got " + shown(j_));
        return v;
    }
    // Integers may be written 32 or 32.0.
    long long integer() const {
        if (j_.is_number_integer()) return j_.get<long long>();
        if (j_.is_number_float()) {
            const double v = j_.get<double>();
            if (std::isfinite(v) && v == std::floor(v) && std::fabs(v) < 9e15) return (long long)v;
            fail(path_, "must be an integer, got " + shown(j_));
        }
        failType(path_, "an integer", j_);
    }
    // A number that fits a float; the range rules are validate()'s.
    float real() const { return float(number()); }
    // An integer that fits an int, so none is cut on the way. The range rules are validate()'s;
    // a whole number past an int is refused here, with the field's own range [lo,hi] (or `rule`).
    int integer32(long long lo, long long hi, const std::string& rule = "") const {
        const double v = j_.is_number() ? j_.get<double>() : 0.0;  // exact enough to compare with an int's range
        const bool whole = j_.is_number_integer() || (std::isfinite(v) && v == std::floor(v));
        if (whole && (v < double(std::numeric_limits<int>::min()) || v > double(std::numeric_limits<int>::max())))
            fail(path_, (rule.empty() ? "must be an integer in [" + std::to_string(lo) + "," + std::to_string(hi) + "]" : rule) +
                            ", got " + shown(j_));
        return int(integer());
    }
    bool boolean() const {
        if (!j_.is_boolean()) failType(path_, "a boolean", j_);
        return j_.get<bool>();
    }
    std::string string() const {
        if (!j_.is_string()) failType(path_, "a string", j_);
        return j_.get<std::string>();
    }

    // `table` lists {value, name} pairs: the enum spellings of texview/scene.h.
    template <class Table>
    auto enumeration(const Table& table) const -> decltype(table[0].value) {
        if (j_.is_string()) {
            const std::string s = j_.get<std::string>();
            for (const auto& e : table)
                if (s == e.name) return e.value;
        }
        std::string names;
        for (const auto& e : table) names += (names.empty() ? "" : ", ") + std::string(e.name);
        fail(path_, "must be one of " + names + ", got " + shown(j_));
    }

    template <int N>
    glm::vec<N, float> vec() const {
        const char* what = N == 3 ? "an array of 3 numbers" : "an array of 2 numbers";
        if (!j_.is_array()) failType(path_, what, j_);
        if (j_.size() != std::size_t(N))
            fail(path_, std::string("must be ") + what + ", got " + std::to_string(j_.size()) + " element" +
                            (j_.size() == 1 ? "" : "s"));
        glm::vec<N, float> v;
        for (int i = 0; i < N; ++i) {
            if (!j_[i].is_number()) fail(path_, std::string("must be ") + what + ", element " + std::to_string(i) +
                                                     " is " + j_[i].type_name());
            v[i] = float(Node(j_[i], index(path_, i)).number());
        }
        return v;
    }

private:
    const Json& j_;
    std::string path_;
};

}  // namespace texview::json
