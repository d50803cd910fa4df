#pragma once
// Units, in one place. erythro computes in nm, pN and pN nm (1 pN nm = 1e-21 J) at T = 300 K;
// it reports moduli in uN/m (1 pN/nm = 1000 uN/m), bending moduli in J and cell sizes in um.
namespace erythro::core::units {

inline constexpr double boltzmann_J_per_K = 1.380649e-23;  // exact (SI 2019)
inline constexpr double temperature_K = 300.0;
// kB T in pN nm: 1.380649e-23 J/K * 300 K = 4.141947e-21 J.
inline constexpr double kBT = boltzmann_J_per_K * temperature_K * 1e21;

inline constexpr double J_per_pN_nm = 1e-21;
inline constexpr double uN_per_m_per_pN_per_nm = 1000.0;
inline constexpr double um_per_nm = 1e-3;
inline constexpr double um2_per_nm2 = 1e-6;
inline constexpr double um3_per_nm3 = 1e-9;
inline constexpr double pi = 3.14159265358979323846;
inline constexpr double rad_per_deg = pi / 180.0;

}  // namespace erythro::core::units
