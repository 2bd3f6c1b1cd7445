// Number formatting for messages (the core does not depend on a formatting library).
#pragma once

#include <string>

namespace imhap {

// A number as people read it: up to 6 significant digits, no trailing zeros ("0.45", "1e-06").
std::string FormatNumber(double value);

// A number that reads back to the same double ("0.45", "0.12345678901234566").
std::string FormatExact(double value);

// A number with a fixed count of decimals ("0.450").
std::string FormatFixed(double value, int decimals);

}  // namespace imhap
