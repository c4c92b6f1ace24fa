#pragma once
// The properties both CSV targets check on a ReadReport.

#include "fuzz_check.hpp"
#include "io/sightings_csv.hpp"

namespace ldst::fuzz {

/// Every skipped row has an issue, every issue a message, and the counts add up.
inline void CheckReport(const io::ReadReport& report, std::size_t rows_returned) {
  LDST_FUZZ_CHECK(report.rows_read == rows_returned, "rows_read counts the rows returned");
  LDST_FUZZ_CHECK(report.issues.size() >= report.rows_skipped, "each skipped row has an issue");
  for (const io::RowIssue& issue : report.issues) {
    LDST_FUZZ_CHECK(!issue.message.empty(), "an issue says what is wrong");
    LDST_FUZZ_CHECK(issue.line >= 1, "an issue names its line");
  }
}

}  // namespace ldst::fuzz
