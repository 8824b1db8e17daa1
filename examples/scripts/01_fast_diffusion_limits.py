"""Closed-form limits of the theory (sections 5.1-5.2): critical swelling, homeostatic
pressure and the growth rate under pressure, for the tumor material (Table 2)."""

from swellgrow.physics import limits

chi, g = 0.6, 4e-5  # Table 2 / section 5.6: chi and G/mu*
dmu0, eta = limits.conversion_energy(chi, g, eta=0.972)
ph = limits.p_homeostatic(chi, dmu0, g)
print(f"critical conversion energy: {limits.dmu0_crit(chi, g):.6f} mu*")
print(f"free solid fraction phi_f = {limits.phi_free(chi, g):.4f}")
print(f"critical solid fraction phi_c = {limits.phi_crit(chi, dmu0, g):.4f}")
print(f"homeostatic pressure P_h = {ph:.3f} G")
for frac in (0.0, 0.25, 0.5, 0.75, 1.0):
    rate = limits.growth_rate(frac * ph, chi, dmu0, g)
    print(f"  P_b = {frac:4.2f} P_h: growth rate {rate:.4f} (free = 1)")
