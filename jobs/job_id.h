#pragma once
// Job ids, apart from the queue: the HTTP routes check them without a database.
#include <string>
#include <string_view>

namespace rad::jobs {

// A new job id: 16 random bytes as 32 lowercase hex digits.
std::string newJobId();
// Whether `id` has the form newJobId() gives (so it is safe in a path).
bool isJobId(std::string_view id);

}  // namespace rad::jobs
