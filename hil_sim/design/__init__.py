"""Ground tool: the sliding-mode controller design (Healey & Lienard procedure, as in the paper).

Linearise the vehicle at the cruise speed u0 (the paper's Eqs. 7 and 13 from the vehicle's coefficients, with a
numerical linearisation of the full nonlinear plant as a cross-check), place the closed-loop poles with one at
zero, take the left eigenvector of that zero pole as the sliding surface h, and derive k and (h^T b)^-1.
The output is a gains file that the firmware loads; the firmware never runs this code.
"""
