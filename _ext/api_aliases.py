"""Let ``graspnb.assess_stability`` find ``graspnb.model.stability.assess_stability``.

The API page documents each object once, in the module that defines it. The
chapters and docstrings also name objects as the package exports them
(``graspnb.Grasp``) or as a module imports them (``GraspArray`` in
``graspnb.model.stability``). A reference that Sphinx cannot resolve is looked up
by importing the name it gives and, when that is a graspnb object, resolved
to where the object is defined. A field of a class that its docstring lists under
"Attributes" (a dataclass field: numpydoc makes no target of it), named from a method
as ``:attr:`motion```, resolves to the class.
"""

import importlib

from sphinx.util import logging

logger = logging.getLogger(__name__)


def _canonical(target: str, module: str | None):
    candidates = [target] if module is None else [f"{module}.{target}", target]
    for name in candidates:
        parts = name.split(".")
        for split in range(len(parts) - 1, 0, -1):
            try:
                obj = importlib.import_module(".".join(parts[:split]))
            except ImportError:
                continue
            try:
                for attribute in parts[split:]:
                    obj = getattr(obj, attribute)
            except AttributeError:
                break
            home = getattr(obj, "__module__", None)
            qualname = getattr(obj, "__qualname__", None)
            if isinstance(obj, type(importlib)):  # a module
                return obj.__name__
            if home and qualname and home.startswith("graspnb"):
                return f"{home}.{qualname}"
            break
    return None


def _field_owner(target: str, module: str | None, cls: str | None):
    """The class of which ``target`` is a field, where a method of it names the field."""
    if "." in target or not (module and cls):
        return None
    try:
        owner = importlib.import_module(module)
        for attribute in cls.split("."):
            owner = getattr(owner, attribute)
    except (ImportError, AttributeError):
        return None
    fields = set(getattr(owner, "__dataclass_fields__", {})) | set(
        getattr(owner, "__annotations__", {}))
    return f"{module}.{cls}" if target in fields else None


def _resolve(app, env, node, contnode):
    if node.get("refdomain") != "py":
        return None
    target = node.get("reftarget", "")
    if node["reftype"] == "attr":
        owner = _field_owner(target, node.get("py:module"), node.get("py:class"))
        if owner is not None:
            return env.get_domain("py").resolve_xref(env, node["refdoc"], app.builder, "class",
                                                     owner, node, contnode)
    canonical = _canonical(target, node.get("py:module"))
    if canonical is None or canonical == target:
        return None
    domain = env.get_domain("py")
    return domain.resolve_xref(env, node["refdoc"], app.builder, node["reftype"], canonical,
                               node, contnode)


def setup(app):
    app.connect("missing-reference", _resolve)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
