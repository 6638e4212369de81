// SPDX-License-Identifier: MIT
// Explicit physical units. A quantity carries its unit in its type, so a value in
// mg can never be passed where g is expected; conversions are named functions.
#pragma once

#include <compare>
#include <numbers>

namespace tilt {

template <class Unit>
class quantity {
public:
	constexpr quantity() = default;
	constexpr explicit quantity(double v) : v_(v) {}
	[[nodiscard]] constexpr double value() const { return v_; }

	constexpr quantity &operator+=(quantity o) { v_ += o.v_; return *this; }
	constexpr quantity &operator-=(quantity o) { v_ -= o.v_; return *this; }
	constexpr quantity &operator*=(double k) { v_ *= k; return *this; }
	constexpr quantity &operator/=(double k) { v_ /= k; return *this; }
	friend constexpr quantity operator+(quantity a, quantity b) { return quantity(a.v_ + b.v_); }
	friend constexpr quantity operator-(quantity a, quantity b) { return quantity(a.v_ - b.v_); }
	friend constexpr quantity operator-(quantity a) { return quantity(-a.v_); }
	friend constexpr quantity operator*(quantity a, double k) { return quantity(a.v_ * k); }
	friend constexpr quantity operator*(double k, quantity a) { return quantity(a.v_ * k); }
	friend constexpr quantity operator/(quantity a, double k) { return quantity(a.v_ / k); }
	friend constexpr double operator/(quantity a, quantity b) { return a.v_ / b.v_; }
	friend constexpr auto operator<=>(quantity, quantity) = default;

private:
	double v_ = 0.0;
};

struct g_unit;       // standard gravity, 9.80665 m/s²
struct mg_unit;      // 1/1000 g
struct deg_unit;     // angle, degrees
struct rad_unit;     // angle, radians
struct celsius_unit; // temperature, °C
struct dps_unit;     // angular rate, °/s

using g_force = quantity<g_unit>;
using milli_g = quantity<mg_unit>;
using degrees = quantity<deg_unit>;
using radians = quantity<rad_unit>;
using celsius = quantity<celsius_unit>;
using deg_per_s = quantity<dps_unit>;

inline constexpr double standard_gravity = 9.80665; // m/s² per g

constexpr milli_g to_mg(g_force a) { return milli_g(a.value() * 1000.0); }
constexpr g_force to_g(milli_g a) { return g_force(a.value() / 1000.0); }
constexpr radians to_rad(degrees a) { return radians(a.value() * std::numbers::pi / 180.0); }
constexpr degrees to_deg(radians a) { return degrees(a.value() * 180.0 / std::numbers::pi); }

namespace literals {
constexpr g_force operator""_g(long double v) { return g_force(static_cast<double>(v)); }
constexpr g_force operator""_g(unsigned long long v) { return g_force(static_cast<double>(v)); }
constexpr milli_g operator""_mg(long double v) { return milli_g(static_cast<double>(v)); }
constexpr milli_g operator""_mg(unsigned long long v) { return milli_g(static_cast<double>(v)); }
constexpr degrees operator""_deg(long double v) { return degrees(static_cast<double>(v)); }
constexpr degrees operator""_deg(unsigned long long v) { return degrees(static_cast<double>(v)); }
constexpr celsius operator""_degC(long double v) { return celsius(static_cast<double>(v)); }
constexpr celsius operator""_degC(unsigned long long v) { return celsius(static_cast<double>(v)); }
constexpr deg_per_s operator""_dps(long double v) { return deg_per_s(static_cast<double>(v)); }
constexpr deg_per_s operator""_dps(unsigned long long v) { return deg_per_s(static_cast<double>(v)); }
} // namespace literals

} // namespace tilt
