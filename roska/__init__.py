"""roska: reward-policy co-evolution for language-instructed robot skill acquisition."""

__version__ = "0.1.0"
