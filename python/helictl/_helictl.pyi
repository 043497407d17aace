"""Types of the extension module (the engine); `helictl/__init__.py` is the public face."""

from typing import Any, Dict, List, Mapping, Optional, Tuple, Union
from os import PathLike

__version__: str

class ScenarioError(ValueError):
    """A scenario that cannot be used: the dotted `key`, the 1-based `line`, the `rule`."""

    key: Optional[str]
    line: Optional[int]
    rule: str

class Scenario:
    """A validated scenario: the TOML text it came from and the overrides set on it."""

    @staticmethod
    def paper() -> "Scenario": ...
    @staticmethod
    def load(path: Union[str, "PathLike[str]"]) -> "Scenario": ...
    @staticmethod
    def from_toml(text: str) -> "Scenario": ...
    def set(self, key: str, value: Any) -> "Scenario": ...
    def to_toml(self, resolved: bool = False) -> str: ...
    def check(self, allow_large: bool = False) -> Dict[str, Dict[str, Any]]: ...
    def copy(self) -> "Scenario": ...
    @property
    def name(self) -> str: ...
    @property
    def controllers(self) -> List[Dict[str, str]]: ...
    @property
    def warnings(self) -> List[str]: ...
    @property
    def overrides(self) -> List[Tuple[str, str]]: ...

def linearize(
    measurement: Mapping[str, float],
    reference: Mapping[str, float],
    params: Optional[Union[Scenario, str]] = None,
) -> Dict[str, Any]: ...
def measurement_names() -> List[str]: ...
def reference_names() -> List[str]: ...
def timeseries_columns() -> List[str]: ...
def run_scenario(
    scenario: Union[Scenario, str],
    controllers: Optional[Dict[str, Any]] = None,
    allow_large: bool = False,
) -> Dict[str, Any]: ...
def montecarlo_study(
    scenario: Union[Scenario, str],
    runs: int,
    seed: int = 0,
    controllers: str = "all",
    threads: int = 0,
    shard: Tuple[int, int] = (1, 1),
    out: Optional[str] = None,
    keep: int = 0,
    allow_large: bool = False,
) -> bytes: ...
def montecarlo_python(
    scenario: Union[Scenario, str],
    runs: int,
    controllers: Dict[str, Any],
    seed: int = 0,
    threads: int = 0,
    shard: Tuple[int, int] = (1, 1),
    allow_large: bool = False,
) -> Tuple[bytes, Optional[BaseException]]: ...
def merge(dirs: List[str], out: str, partial: bool = False) -> bytes: ...
