"""Registry of element variants; importing this package registers every built-in variant."""
from .base import ElementVariant, element_names, get_element
from . import assumed, p48, p48ps  # noqa: F401  (registration by import)

__all__ = ["ElementVariant", "element_names", "get_element"]
