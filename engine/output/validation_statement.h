#pragma once
// The validation statement report.html prints: the CIE 171:2006 analytical cases this program
// runs (tests/engine/validation/cie171_test.cpp), each with its number of points and the largest
// error measured, as tabled in docs/validation.md. A unit test (ValidationStatement.MatchesDocs)
// reads that table and fails when the two differ, so the report cannot claim what the docs do not.
#include <span>
#include <string_view>

namespace rad {

struct ValidationCase {
  std::string_view id;      // "5.2"
  std::string_view title;   // what the case is
  int points;               // rows of the docs' table
  double worst_error_percent;  // the largest |error| over them, as printed there
  std::string_view criterion;  // the per-point criterion
};

inline constexpr std::string_view kValidationSuite = "CIE 171:2006";
inline constexpr std::string_view kValidationSuiteTitle =
    "Test cases to assess the accuracy of lighting computer programs";
std::span<const ValidationCase> validationCases();
// The cases left out, and why (a sentence).
std::string_view validationLeftOut();

}  // namespace rad
