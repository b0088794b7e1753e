"""Flotilla's side of a law in Python: activating a virtual environment, importing the law's
module, checking its class, and saying where an exception happened. Compiled once into the
embedded interpreter by crates/python (interpreter.rs); the calls of a run (update, state,
snapshot) go from Rust straight to the law's object."""

import importlib.util
import inspect
import os
import site
import sys
import traceback

# The methods a law's class has, with the arguments they are called with (self excepted).
REQUIRED = {"state": (), "update": ("step", "heard")}
OPTIONAL = {"snapshot": ()}
CONSTRUCTOR = ("agent", "initial", "params")


def activate(venv):
    """Puts the virtual environment at `venv` on sys.path as its own interpreter would: its
    site-packages (with their .pth files), and the base installation's only if its pyvenv.cfg
    includes them. Returns a warning, or None."""
    venv = os.fspath(venv)
    version = "python%d.%d" % sys.version_info[:2]
    packages = os.path.join(venv, "lib", version, "site-packages")
    if not os.path.isdir(packages):
        return (
            "VIRTUAL_ENV=%s has no lib/%s/site-packages: it was made by another Python than "
            "the %s this flotilla-python embeds, so its packages are not used; make it with "
            "%s -m venv" % (venv, version, sys.version.split()[0], sys.executable)
        )
    settings = {}
    try:
        with open(os.path.join(venv, "pyvenv.cfg"), encoding="utf-8") as cfg:
            for line in cfg:
                key, _, value = line.partition("=")
                settings[key.strip().lower()] = value.strip()
    except OSError:
        pass
    base = set(site.getsitepackages() + [site.getusersitepackages()])
    first_base = next((i for i, p in enumerate(sys.path) if p in base), len(sys.path))
    if settings.get("include-system-site-packages", "false").lower() != "true":
        sys.path[:] = [p for p in sys.path if p not in base]
        first_base = len(sys.path)
    before = list(sys.path)
    site.addsitedir(packages)
    added = [p for p in sys.path if p not in before]
    sys.path[:] = before[:first_base] + added + before[first_base:]
    sys.prefix = sys.exec_prefix = venv
    warning = None
    home = settings.get("home")
    if home and os.path.realpath(home) != os.path.realpath(os.path.dirname(sys.executable)):
        warning = (
            "VIRTUAL_ENV=%s was made by the Python in %s; flotilla-python embeds %s (%s): its "
            "packages are used, built for another interpreter"
            % (venv, home, sys.executable, sys.version.split()[0])
        )
    return warning


def import_law(path):
    """The module at `path`, imported as a script would be: its folder first on sys.path, its
    name its file's stem."""
    path = os.fspath(path)
    folder = os.path.dirname(os.path.abspath(path))
    if folder not in sys.path:
        sys.path.insert(0, folder)
    sys.argv = [path]
    name = os.path.splitext(os.path.basename(path))[0]
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    try:
        spec.loader.exec_module(module)
    except BaseException:
        del sys.modules[name]
        raise
    return module


def line_of(thing):
    """The line a class or function is defined at, or None."""
    try:
        return inspect.getsourcelines(thing)[1]
    except (OSError, TypeError):
        return None


def find_class(module, name):
    """(the class `name` of `module`, the line it is defined at, None), or (None, line, what is
    missing)."""
    found = getattr(module, name, None)
    if not inspect.isclass(found):
        classes = sorted(
            n for n, v in vars(module).items()
            if inspect.isclass(v) and v.__module__ == module.__name__
        )
        said = "it defines the classes " + ", ".join(classes) if classes else "it defines no class"
        what = "no class" if found is None else "a %s, not a class," % type(found).__name__
        return None, None, "%s named %s ([python] class); %s" % (what, name, said)
    line = line_of(found)
    for method, arguments in list(REQUIRED.items()) + list(OPTIONAL.items()):
        attribute = getattr(found, method, None)
        wanted = "%s(self%s)" % (method, "".join(", " + a for a in arguments))
        if attribute is None:
            if method in OPTIONAL:
                continue
            return None, line, "class %s has no method %s: add it" % (name, wanted)
        problem = _refuses(attribute, (None,) + tuple(None for _ in arguments))
        if problem:
            return None, line_of(attribute) or line, "%s.%s cannot be called as %s: %s" % (
                name, method, wanted, problem)
    problem = _refuses(found.__init__, (None,) + tuple(None for _ in CONSTRUCTOR))
    if problem:
        return None, line_of(found.__init__) or line, (
            "%s(agent, initial, params) cannot be called: %s" % (name, problem))
    return found, line, None


def _refuses(function, arguments):
    """Why `function` cannot take `arguments`, or None (also when its signature is unknown)."""
    if not callable(function):
        return "it is a %s, not a method" % type(function).__name__
    try:
        inspect.signature(function).bind(*arguments)
    except TypeError as e:
        return str(e)
    except ValueError:
        return None
    return None


def has_snapshot(cls):
    return callable(getattr(cls, "snapshot", None))


def where(exc, law_file):
    """(file, line, message) of exception `exc`: for a syntax error its own place, otherwise the
    innermost frame of the traceback in the law's file (or the innermost frame at all)."""
    if isinstance(exc, SyntaxError) and exc.filename:
        return exc.filename, exc.lineno, "%s: %s" % (type(exc).__name__, exc.msg)
    message = "".join(traceback.format_exception_only(type(exc), exc)).strip()
    frames = _frames(exc)
    law = os.path.realpath(law_file)
    in_law = [f for f in frames if _same(f.filename, law)]
    chosen = in_law[-1] if in_law else (frames[-1] if frames else None)
    if chosen is None:
        return law_file, None, message
    return chosen.filename, chosen.lineno, message


def _same(filename, real):
    try:
        return os.path.realpath(filename) == real
    except (TypeError, ValueError):
        return False


def _frames(exc):
    """The traceback's frames without this file's and importlib's."""
    return [
        f for f in traceback.extract_tb(exc.__traceback__)
        if f.filename != __file__ and not f.filename.startswith("<frozen importlib")
    ]


def format_traceback(exc):
    """The traceback as Python prints it, without this file's and importlib's frames."""
    lines = ["Traceback (most recent call last):\n"]
    lines += traceback.format_list(_frames(exc))
    lines += traceback.format_exception_only(type(exc), exc)
    return "".join(lines).rstrip()
