"""A growing tumor spheroid with diffusion-consumption (section 5.6), from physical
parameters: the growing rim, the critical swelling in the core, the stresses."""

from pathlib import Path

from swellgrow.physics import limits
from swellgrow.scenario import load_scenario
from swellgrow.solve import solve

here = Path(__file__).resolve().parent
scenario = load_scenario(here.parent / "tumor_free_physical.toml")
result = solve(scenario)
days = scenario.units.to_user_time(result.t)
for d, j in zip(days, result.J_over_J0, strict=True):
    print(f"{d:5.1f} days: volume / initial volume = {j:10.3f}")
par = result.parameters
js_c = 1 / limits.phi_crit(par["chi"], par["dmu0_bar"], par["G_over_mustar"], par["K_over_G"])
core, rim = result.profiles["Js"][-1][0], result.profiles["Js"][-1][-1]
print(f"at 20 days: Js in the core {core:.4f} (critical {js_c:.4f}), at the rim {rim:.4f}")
print(f"radial stress in the core {result.profiles['T_r'][-1][0]:.2f} G (tensile)")
print(f"solver: {result.stats['steps']} steps, {result.stats['jacobians']} Jacobians")
