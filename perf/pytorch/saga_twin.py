"""The PyTorch twin of saga's networks, for the scripts of this folder: saga's Python package's
saga.torch (python/saga/torch.py), loaded by its path so that these scripts need neither the
package's C++ extension nor PYTHONPATH. Everything of it is here under the same names."""
import importlib.util
import os

_path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python", "saga", "torch.py")
_spec = importlib.util.spec_from_file_location("saga_torch_twin", _path)
_twin = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_twin)
globals().update({k: v for k, v in vars(_twin).items() if not k.startswith("__")})
