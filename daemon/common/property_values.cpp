// SPDX-License-Identifier: MIT
#include "property_values.hpp"

#include <string_view>

#include <systemd/sd-bus.h>

namespace tiltd {

namespace {

property_value empty_value(std::string_view signature)
{
	if (signature == "d")
		return no_reading;
	if (signature == "b")
		return false;
	if (signature == "u")
		return std::uint32_t{0};
	if (signature == "t")
		return std::uint64_t{0};
	if (signature == "s")
		return std::string();
	if (signature == "ad")
		return std::vector<double>();
	return std::vector<capture_row>();
}

template <class... F>
struct overloaded : F... {
	using F::operator()...;
};
template <class... F>
overloaded(F...) -> overloaded<F...>;

} // namespace

property_values::property_values()
{
	for (const auto &p : tilt1::properties)
		v_[tilt1::index(p.id)] = empty_value(p.signature);
}

const char *signature_of(const property_value &v)
{
	return std::visit(overloaded{
				  [](double) { return "d"; },
				  [](bool) { return "b"; },
				  [](std::uint32_t) { return "u"; },
				  [](std::uint64_t) { return "t"; },
				  [](const std::string &) { return "s"; },
				  [](const std::vector<double> &) { return "ad"; },
				  [](const std::vector<capture_row> &) { return "a(sudd)"; },
			  },
			  v);
}

int append_value(sd_bus_message *m, const property_value &v)
{
	return std::visit(overloaded{
				  [m](double d) { return sd_bus_message_append_basic(m, 'd', &d); },
				  [m](bool b) {
					  const int i = b;
					  return sd_bus_message_append_basic(m, 'b', &i);
				  },
				  [m](std::uint32_t u) { return sd_bus_message_append_basic(m, 'u', &u); },
				  [m](std::uint64_t t) { return sd_bus_message_append_basic(m, 't', &t); },
				  [m](const std::string &s) { return sd_bus_message_append_basic(m, 's', s.c_str()); },
				  [m](const std::vector<double> &ds) {
					  return sd_bus_message_append_array(m, 'd', ds.data(), ds.size() * sizeof(double));
				  },
				  [m](const std::vector<capture_row> &rows) {
					  int r = sd_bus_message_open_container(m, 'a', "(sudd)");
					  for (const auto &c : rows) {
						  if (r < 0)
							  return r;
						  r = sd_bus_message_append(m, "(sudd)", c.position.c_str(), c.samples,
									    c.temperature, c.noise_mg);
					  }
					  return r < 0 ? r : sd_bus_message_close_container(m);
				  },
			  },
			  v);
}

int append_entry(sd_bus_message *m, const char *name, const property_value &v)
{
	int r = sd_bus_message_open_container(m, 'e', "sv");
	if (r >= 0)
		r = sd_bus_message_append_basic(m, 's', name);
	if (r >= 0)
		r = sd_bus_message_open_container(m, 'v', signature_of(v));
	if (r >= 0)
		r = append_value(m, v);
	if (r >= 0)
		r = sd_bus_message_close_container(m);
	if (r >= 0)
		r = sd_bus_message_close_container(m);
	return r;
}

int append_dict(sd_bus_message *m, const property_values &values, std::uint32_t mask)
{
	int r = sd_bus_message_open_container(m, 'a', "{sv}");
	for (const auto &p : tilt1::properties) {
		if (r < 0)
			return r;
		if (mask & tilt1::bit(p.id))
			r = append_entry(m, p.name, values[p.id]);
	}
	return r < 0 ? r : sd_bus_message_close_container(m);
}

} // namespace tiltd
