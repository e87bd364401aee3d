#include "stats.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace texview::app {

double median(std::vector<double> v) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

Spread spreadOf(std::vector<double> v) {
    Spread s;
    if (v.empty()) return s;
    std::sort(v.begin(), v.end());
    const auto quantile = [&](double q) {
        const double at = q * double(v.size() - 1);
        const std::size_t lo = std::size_t(std::floor(at)), hi = std::min(lo + 1, v.size() - 1);
        return v[lo] + (v[hi] - v[lo]) * (at - double(lo));
    };
    s.min = v.front();
    s.q1 = quantile(0.25);
    s.median = median(v);
    s.q3 = quantile(0.75);
    s.max = v.back();
    return s;
}

LinearFit fitLine(const std::vector<double>& xs, const std::vector<double>& ys) {
    LinearFit f;
    const std::size_t n = std::min(xs.size(), ys.size());
    if (n == 0) return f;
    const double mx = std::accumulate(xs.begin(), xs.begin() + long(n), 0.0) / double(n);
    const double my = std::accumulate(ys.begin(), ys.begin() + long(n), 0.0) / double(n);
    double sxy = 0, sxx = 0, syy = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sxy += (xs[i] - mx) * (ys[i] - my);
        sxx += (xs[i] - mx) * (xs[i] - mx);
        syy += (ys[i] - my) * (ys[i] - my);
    }
    f.slope = sxx > 0 ? sxy / sxx : 0;
    f.intercept = my - f.slope * mx;
    f.r2 = sxx > 0 && syy > 0 ? sxy * sxy / (sxx * syy) : 1;
    return f;
}

}  // namespace texview::app
