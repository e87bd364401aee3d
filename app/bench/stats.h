#pragma once
// Statistics of timed frames and study series: the median both benches report, the spread the
// study charts as error bars, and the least-squares line the coursework fitted to ms against N.
#include <vector>

namespace texview::app {

// Median of the values (the mean of the middle two for an even count); 0 for none.
double median(std::vector<double> values);

// Where the middle half and the extremes of a sample lie.
struct Spread {
    double min = 0, q1 = 0, median = 0, q3 = 0, max = 0;
};
// Quartiles by linear interpolation between order statistics; all 0 for an empty sample.
Spread spreadOf(std::vector<double> values);

// y = intercept + slope * x by least squares, and R^2 (1 when y is constant or x has one value).
struct LinearFit {
    double intercept = 0, slope = 0, r2 = 1;
};
LinearFit fitLine(const std::vector<double>& xs, const std::vector<double>& ys);

}  // namespace texview::app
