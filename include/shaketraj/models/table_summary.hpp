#pragma once
/// \file table_summary.hpp
/// The derived quantities a lab engineer checks first for a table (`shaketraj describe`).

#include <array>
#include <complex>
#include <string>

#include "shaketraj/models/linearization.hpp"
#include "shaketraj/models/table_params.hpp"

namespace shaketraj {

/// Capacities and modal data of a table.
struct TableSummary {
  double oil_column_hz = 0;         ///< oil-column natural frequency at mid-stroke [Hz]
  double oil_column_damping = 0;    ///< its damping ratio [-]
  std::array<std::complex<double>, 4> eigenvalues{};  ///< eq. 11 linearisation [1/s]
  double no_load_flow = 0;          ///< flow at full opening with no load [m^3/s]
  double no_load_velocity = 0;      ///< table speed at that flow [m/s]
  double force_capacity = 0;        ///< Ap (Ps - Pr) [N]
  double max_bare_acceleration = 0; ///< force capacity / Mt [m/s^2]
  double stroke = 0;                ///< total stroke 2 x0 [m]
  double valve_gain = 0;            ///< e of eq. 11: dP1'/du at mid-stroke [Pa/(m s)]
  double laminar_slope = 0;         ///< c of eq. 11 [1/s]
};

/// Computes the summary of a table (the parameters must be valid).
TableSummary summarizeTable(const TableParams& p);

/// Human-readable report: parameters and derived quantities.
std::string formatTableSummary(const TableParams& p, const TableSummary& s, const std::string& name = {});

}  // namespace shaketraj
