// Whether an answer's Vary lists a field: as a whole token of its comma-separated lists, so that
// "Accept" is not found in "Accept-Encoding". Fails the test when the field is listed twice.
#pragma once

#include <gtest/gtest.h>
#include <httplib.h>

#include <string>

namespace lightcast::testing {

inline bool varies_on(const httplib::Response& r, const std::string& field) {
  int found = 0;
  for (size_t i = 0; i < r.get_header_value_count("Vary"); ++i) {
    const std::string v = r.get_header_value("Vary", i);
    size_t a = 0;
    while (a <= v.size()) {
      size_t b = v.find(',', a);
      if (b == std::string::npos) b = v.size();
      std::string t = v.substr(a, b - a);
      t.erase(0, t.find_first_not_of(' '));
      t.erase(t.find_last_not_of(' ') + 1);
      found += t == field;
      a = b + 1;
    }
  }
  EXPECT_LE(found, 1) << field << " listed twice";
  return found == 1;
}

}  // namespace lightcast::testing
