# Muscle spring-damper and seat-width parameter sets.
# PROVISIONAL: the thesis's tuned values are not in the seed (only their indices,
# Tables 4.1/4.2). These sets are spread from stiff (A) to compliant (G) inside the
# search bounds of Tables 3.2/3.3, until `occupant tune` replaces them (issue 5).
status: provisional
source: "assumed: log-spaced between stiff and compliant ends inside S Tables 3.2/3.3"
units:
  k_theta: N*m/rad
  k_phi: N*m/rad
  c_theta: N*m*s/rad
  c_phi: N*m*s/rad
  k_theta1: N*m/rad
  k_theta2: N*m/rad
  c_theta1: N*m*s/rad
  c_theta2: N*m*s/rad
  gamma_seat: deg
bounds:
  single:  # S Table 3.2
    k_theta: [50, 1500]
    k_phi: [50, 1500]
    c_theta: [10, 400]
    c_phi: [10, 400]
    gamma_seat: [0.1, 10]
  double:  # S Table 3.3
    k_theta1: [50, 1500]
    k_phi: [50, 1500]
    k_theta2: [10, 400]
    c_theta1: [10, 400]
    c_phi: [10, 400]
    c_theta2: [10, 400]
    gamma_seat: [0.1, 10]
single:
  SA: {k_theta: 1200, k_phi: 1000, c_theta: 200, c_phi: 160, gamma_seat: 2.0}
  SB: {k_theta: 950, k_phi: 800, c_theta: 170, c_phi: 135, gamma_seat: 3.0}
  SC: {k_theta: 750, k_phi: 640, c_theta: 140, c_phi: 115, gamma_seat: 4.0}
  SD: {k_theta: 600, k_phi: 510, c_theta: 120, c_phi: 95, gamma_seat: 5.0}
  SE: {k_theta: 470, k_phi: 410, c_theta: 100, c_phi: 80, gamma_seat: 6.0}
  SF: {k_theta: 370, k_phi: 330, c_theta: 85, c_phi: 68, gamma_seat: 7.0}
  SG: {k_theta: 300, k_phi: 260, c_theta: 70, c_phi: 57, gamma_seat: 8.0}
double:
  DA: {k_theta1: 1200, k_phi: 1000, k_theta2: 300, c_theta1: 200, c_phi: 160, c_theta2: 40, gamma_seat: 2.0}
  DB: {k_theta1: 950, k_phi: 800, k_theta2: 230, c_theta1: 170, c_phi: 135, c_theta2: 34, gamma_seat: 3.0}
  DC: {k_theta1: 750, k_phi: 640, k_theta2: 180, c_theta1: 140, c_phi: 115, c_theta2: 29, gamma_seat: 4.0}
  DD: {k_theta1: 600, k_phi: 510, k_theta2: 140, c_theta1: 120, c_phi: 95, c_theta2: 25, gamma_seat: 5.0}
  DE: {k_theta1: 470, k_phi: 410, k_theta2: 110, c_theta1: 100, c_phi: 80, c_theta2: 21, gamma_seat: 6.0}
  DF: {k_theta1: 370, k_phi: 330, k_theta2: 85, c_theta1: 85, c_phi: 68, c_theta2: 18, gamma_seat: 7.0}
  DG: {k_theta1: 300, k_phi: 260, k_theta2: 65, c_theta1: 70, c_phi: 57, c_theta2: 15, gamma_seat: 8.0}
