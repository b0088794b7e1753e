"""Ren (2004), Sec. 3.3.1: the continuous-time consensus law (3.3) with gain gamma (C replaced
by gamma C, as in Fig. 3.6), written as a Flotilla law in Python.

Each agent advances its coordination vector xi_i by one forward-Euler step of its own h with
the values it heard this tick (the sampled form of (3.3) that the Rust law `[consensus]`
with scheme = "continuous" runs):

    xi_i <- xi_i + h * gamma * sum_j a_ij (xi_j - xi_i)

Summed in sender order, as the Rust law sums, so the two runs agree to the last bit.
"""


class Consensus:
    def __init__(self, agent, initial, params):
        self.agent = agent  # 1-based, as the run folder names agents
        self.xi = list(initial)
        self.gamma = float(params.get("gamma", 1.0))

    def state(self):
        return self.xi

    def update(self, step, heard):
        next_xi = []
        for c, own in enumerate(self.xi):
            pull = 0.0
            for h in heard:
                pull += h.weight * (h.value[c] - own)
            next_xi.append(own + step.h * (self.gamma * pull))
        self.xi = next_xi
