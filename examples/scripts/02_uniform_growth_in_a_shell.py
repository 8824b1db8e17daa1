"""Uniform growth against a stiffening shell (section 5.2.1, Fig. 6): the volume
approaches the analytic homeostatic limit."""

from swellgrow.scenario import parse_scenario
from swellgrow.solve import solve

scenario = parse_scenario(
    {
        "model": "uniform",
        "material": {"chi": 0.55, "G_over_mustar": 4e-5, "K_over_G": "inf", "eta": 0.95},
        "loading": {"shell": {"Gc_over_G": 250.0, "B_over_A": 1.25, "n": 0.9}},
        "time": {"t_end": 10.0, "output": [0, 1, 2, 5, 10]},
    }
)
result = solve(scenario)
for t, j, js in zip(result.t, result.J_over_J0, result.Js_mean, strict=True):
    print(f"t = {t:5.1f} tau_g   J/J0 = {j:9.5f}   Js = {js:.4f}")
print(f"analytic homeostatic volume J/J0 = {result.homeostatic['J_over_J0']:.5f}")
