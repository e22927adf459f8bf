"""garmentnet: DeepGarment reproduced and extended."""

__version__ = "0.1.0"
