"""The reference setup database, served by versioned ids ``namespace/name-vN``.

Every ``*.yaml`` file under the shipped ``reference_setups`` folder whose kind is ``setup`` or
``sweep`` is an entry; a sweep contributes its own id and the ids of its concrete setups. The
namespace is the family (``paper2015``, ...). Several versions of one name may coexist: the
older ones still load, so old results stay reproducible, but they are marked deprecated and
point to the newest. A miss suggests the closest ids, and asking for a version that does not
exist names the versions that do.
"""

from __future__ import annotations

import difflib
import functools
import re
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path, PurePosixPath
from typing import TYPE_CHECKING

from mrscore.errors import MrscoreError, RegistryError, problem
from mrscore.resources import data_dir
from mrscore.spec.loader import load_setup_or_sweep, read_mapping
from mrscore.spec.setup import GeometryGroundTruth, Setup

if TYPE_CHECKING:
    # Imported where needed: resolving a setup file does not need the sweep models.
    from mrscore.spec.sweep import Sweep

_VERSIONED = re.compile(r"^(?P<name>.+)-v(?P<version>[0-9]+)$")


def split_version(setup_id: str) -> tuple[str, int | None]:
    """``"ns/name-v3"`` -> ``("ns/name", 3)``; an id without ``-vN`` gives ``(id, None)``."""
    m = _VERSIONED.match(setup_id)
    if m is None:
        return setup_id, None
    return m.group("name"), int(m.group("version"))


@dataclass(frozen=True)
class RegistryEntry:
    """One id of the database, as ``mrscore setups list`` shows it.

    Attributes:
        id: the versioned id.
        title: the title, or "".
        family: the namespace (the part before ``/``).
        kind: ``"setup"`` or ``"sweep"``.
        fleet_size: robots of a setup (``None`` for a sweep).
        terrain: the terrain label (sweep axis ``terrain``) or the ground-truth file's name.
        file: the file it is defined in.
        superseded_by: the newest version of the same name when this one is older, else None.
    """

    id: str
    title: str
    family: str
    kind: str
    fleet_size: int | None
    terrain: str
    file: Path
    superseded_by: str | None = None

    @property
    def deprecated(self) -> bool:
        """True when a newer version of the same name exists."""
        return self.superseded_by is not None


def _terrain_of(setup: Setup) -> str:
    if "terrain" in setup.labels:
        return setup.labels["terrain"]
    gt = setup.environment.ground_truth
    name = Path(gt.file if isinstance(gt, GeometryGroundTruth) else gt.yaml).name
    for suffix in (".geometry.yaml", ".yaml", ".yml", ".json"):
        if name.endswith(suffix):
            return name[: -len(suffix)]
    return name


#: Bytes of a file read to find its kind (larger files are parsed).
MAX_SNIFF_BYTES = 1 << 20
_KIND_LINE = re.compile(rb"^kind:[ \t]*([A-Za-z_]+)[ \t]*(?:#.*)?\r?$", re.MULTILINE)


def _sniff_kind(path: Path) -> str | None:
    """The ``kind`` of a YAML file of the database, read from its one top-level ``kind:``
    line without parsing the document (geometry files are large and are read when a setup
    needs them, and a setup or sweep file is parsed once, by its loader); None when the line
    does not tell, and the file is parsed to learn it."""
    try:
        with path.open("rb") as fh:
            head = fh.read(MAX_SNIFF_BYTES)
    except OSError:
        return None
    found = _KIND_LINE.findall(head)
    if len(found) != 1 or len(head) == MAX_SNIFF_BYTES:
        return None
    return str(found[0].decode())


class SetupDatabase:
    """The setups and sweeps found under ``root`` (default: the shipped reference setups).

    Files are read on first use. A file that fails to load does not hide the others: its error
    is kept in :attr:`load_errors` (``mrscore validate`` on the folder shows it in full).
    """

    def __init__(self, root: Path | None = None) -> None:
        self.root = root if root is not None else data_dir("reference_setups")
        self._setups: dict[str, Setup] | None = None
        self._scanned: dict[str, Setup | Sweep] | None = None
        self._built: dict[str, Setup] = {}
        self._sweeps: dict[str, Sweep] = {}
        self._files: dict[str, Path] = {}
        self._errors: list[str] = []

    # ------------------------------------------------------------------ loading

    def _files_to_scan(self) -> Iterator[Path]:
        if not self.root.is_dir():
            return iter(())
        return iter(sorted(p for p in self.root.rglob("*.yaml") if p.is_file()))

    def _scan(self) -> dict[str, Setup | Sweep]:
        """Every id of the database → the setup or sweep that defines it, without expanding
        the sweeps: a sweep's ids come from its id template, so that looking up one id builds
        one setup, not the hundreds of the whole database."""
        if self._scanned is not None:
            return self._scanned
        from mrscore.spec.sweep import Sweep, expand, expanded_ids

        scanned: dict[str, Setup | Sweep] = {}
        for path in self._files_to_scan():
            try:
                sniffed = _sniff_kind(path)
                kind = sniffed if sniffed is not None else read_mapping(path).get("kind")
                if kind not in ("setup", "sweep"):
                    continue  # geometry, map_server YAML and other data the setups reference
                model = load_setup_or_sweep(path)
                if isinstance(model, Sweep):
                    ids = expanded_ids(model)
                    if len(set(ids)) != len(ids):
                        expand(model)  # raises the error that names the two colliding setups
                else:
                    ids = []
            except MrscoreError as exc:
                self._errors.append(str(exc))
                continue
            if not self._claim(model.id, path):
                continue
            scanned[model.id] = model
            if isinstance(model, Sweep):
                self._sweeps[model.id] = model
            for setup_id in ids:
                if self._claim(setup_id, path):
                    scanned[setup_id] = model
        self._scanned = scanned
        return scanned

    def _load(self) -> dict[str, Setup]:
        """Every concrete setup, built (the sweeps expanded); a sweep that does not expand
        contributes none, and its error goes to :attr:`load_errors`."""
        if self._setups is not None:
            return self._setups
        from mrscore.spec.sweep import expand

        setups: dict[str, Setup] = {}
        scanned = self._scan()
        for entry_id, model in scanned.items():
            if isinstance(model, Setup):
                setups[entry_id] = model
                continue
            if entry_id != model.id:
                continue
            try:
                found = expand(model)
            except MrscoreError as exc:
                self._errors.append(str(exc))
                continue
            for setup in found:
                if scanned.get(setup.id) is model:  # not an id another file claimed first
                    setups[setup.id] = setup
        self._setups = setups
        return setups

    def _build(self, setup_id: str) -> Setup | None:
        """The concrete setup ``setup_id``, built alone; None for an unknown id or a sweep's.

        Raises:
            DocumentError: the sweep that defines it does not give a valid setup for it.
        """
        model = self._scan().get(setup_id)
        if model is None:
            return None
        if isinstance(model, Setup):
            return model
        if setup_id == model.id:
            return None
        if self._setups is not None and setup_id in self._setups:
            return self._setups[setup_id]
        if setup_id not in self._built:
            from mrscore.spec.sweep import expand

            (self._built[setup_id],) = expand(model, only={setup_id})
        return self._built[setup_id]

    def _claim(self, entry_id: str, path: Path) -> bool:
        other = self._files.get(entry_id)
        if other is not None:
            self._errors.append(
                problem(path, "id", entry_id, f"is already defined in {other}", "give it a new id")
            )
            return False
        self._files[entry_id] = path
        return True

    @property
    def load_errors(self) -> list[str]:
        """Messages of the files that could not be loaded (empty when all are valid)."""
        self._load()
        return list(self._errors)

    # ------------------------------------------------------------------ queries

    def ids(self) -> list[str]:
        """Ids of every concrete setup, sorted."""
        return sorted(self._load())

    def sweep_ids(self) -> list[str]:
        """Ids of every sweep, sorted."""
        self._scan()
        return sorted(self._sweeps)

    def sweeps(self) -> list[Sweep]:
        """Every sweep, sorted by id."""
        self._scan()
        return [self._sweeps[i] for i in sorted(self._sweeps)]

    def file_of(self, entry_id: str) -> Path:
        """The file that defines ``entry_id``.

        Raises:
            RegistryError: unknown id.
        """
        self._scan()
        if entry_id not in self._files:
            raise self._miss(entry_id)
        return self._files[entry_id]

    def newest(self, entry_id: str) -> str | None:
        """The newest version of the name of ``entry_id`` that exists, or None."""
        name, _ = split_version(entry_id)
        versions = self.history(name)
        return versions[-1] if versions else None

    def history(self, name: str) -> list[str]:
        """Every existing version of ``name`` (an id without ``-vN``), oldest first."""
        self._scan()
        found: list[tuple[int, str]] = []
        for known in self._files:
            base, version = split_version(known)
            if base == name and version is not None:
                found.append((version, known))
        return [i for _, i in sorted(found)]

    def get(self, setup_id: str) -> Setup:
        """The concrete setup ``setup_id`` (with ``base_dir`` set to its file's folder).

        Raises:
            RegistryError: the id is unknown; the message names the closest ids, or the
                versions of the same name that exist.
        """
        setup = self._build(setup_id)
        if setup is None:
            if setup_id in self._sweeps:
                msg = problem(
                    None,
                    "id",
                    setup_id,
                    f"is a sweep of {self._sweeps[setup_id].size} setups, not one setup",
                    "use SetupDatabase.sweep() or one of its concrete ids (mrscore setups list)",
                )
                raise RegistryError(msg)
            raise self._miss(setup_id)
        return setup

    def sweep(self, sweep_id: str) -> Sweep:
        """The sweep ``sweep_id``.

        Raises:
            RegistryError: the id is not a sweep of the database.
        """
        self._scan()
        sweep = self._sweeps.get(sweep_id)
        if sweep is None:
            raise self._miss(sweep_id, among=list(self._sweeps))
        return sweep

    def resolve(self, ref: str) -> Setup | list[Setup]:
        """A setup or sweep by id or by file path; a sweep gives its concrete setups.

        Raises:
            RegistryError: ``ref`` is neither a known id nor an existing file.
            SpecError: the file is not a valid setup or sweep.
        """
        path = Path(ref)
        if path.suffix.lower() in (".yaml", ".yml", ".json") or path.is_file():
            if not path.is_file():
                msg = problem(ref, None, None, "no such file", "check the path, or give a setup id")
                raise RegistryError(msg)
            model = load_setup_or_sweep(path)
            if isinstance(model, Setup):
                return model
            from mrscore.spec.sweep import expand

            return expand(model)
        self._scan()
        if ref in self._sweeps:
            from mrscore.spec.sweep import expand

            return expand(self._sweeps[ref])
        return self.get(ref)

    def entries(self) -> list[RegistryEntry]:
        """Every sweep and concrete setup, sorted by id, with its deprecation status."""
        setups = self._load()
        out: list[RegistryEntry] = []
        for entry_id in sorted(self._files):
            family = entry_id.split("/", 1)[0]
            newest = self.newest(entry_id)
            superseded = newest if newest is not None and newest != entry_id else None
            if entry_id in self._sweeps:
                sweep = self._sweeps[entry_id]
                out.append(
                    RegistryEntry(
                        entry_id,
                        sweep.title or "",
                        family,
                        "sweep",
                        None,
                        ", ".join(
                            name for a in sweep.axes if a.name == "terrain" for name, _ in a.items()
                        ),
                        self._files[entry_id],
                        superseded,
                    )
                )
            else:
                setup = setups[entry_id]
                out.append(
                    RegistryEntry(
                        entry_id,
                        setup.title or "",
                        family,
                        "setup",
                        setup.fleet.size,
                        _terrain_of(setup),
                        self._files[entry_id],
                        superseded,
                    )
                )
        return out

    # ------------------------------------------------------------------ misses

    def _miss(self, setup_id: str, among: list[str] | None = None) -> RegistryError:
        known = among if among is not None else list(self._files)
        name, version = split_version(setup_id)
        versions = [v for v in self.history(name) if v in known]
        if versions and version is None:
            what = "has no version"
            fix = f"add one: {', '.join(versions)} (newest {versions[-1]})"
        elif versions:
            numbers = [split_version(v)[1] or 0 for v in versions]
            if version is not None and 1 <= version < max(numbers):
                what = f"is not in the reference database; it has been replaced by {versions[-1]}"
                fix = f"use {versions[-1]}"
            else:
                what = f"does not exist; the newest version is {versions[-1]}"
                fix = f"use {versions[-1]}" + (
                    f" (all versions: {', '.join(versions)})" if len(versions) > 1 else ""
                )
        else:
            what = "is not in the reference database"
            close = difflib.get_close_matches(setup_id, known, n=3, cutoff=0.6)
            if close:
                fix = "did you mean " + " or ".join(repr(c) for c in close) + "?"
            else:
                fix = "list the ids with: mrscore setups list"
        if self._errors:
            fix += f" ({len(self._errors)} reference file(s) failed to load; run mrscore validate)"
        return RegistryError(problem(None, "id", setup_id, what, fix))


# ---------------------------------------------------------------------- outside the database


def _ground_truth_ref(setup: Setup) -> str:
    gt = setup.environment.ground_truth
    return gt.file if isinstance(gt, GeometryGroundTruth) else gt.yaml


def _with_ground_truth_ref(setup: Setup, ref: str) -> Setup:
    gt = setup.environment.ground_truth
    key = "file" if isinstance(gt, GeometryGroundTruth) else "yaml"
    environment = setup.environment.model_copy(
        update={"ground_truth": gt.model_copy(update={key: ref})}
    )
    return setup.model_copy(update={"environment": environment})


def portable_setup(setup: Setup) -> Setup:
    """``setup`` with its ground-truth path made valid from any folder.

    A terrain file of the shipped database is named by a database reference
    (``mrscore:paper2015/terrains/maze.geometry.yaml``), which every installation of mrscore
    resolves; a file elsewhere by its absolute path (valid on this machine). A path that is
    already a database reference or absolute is kept. The result differs from ``setup`` in
    that one string; a database reference keeps the setup's content hash
    (:func:`mrscore.spec.hashing.setup_hash`), an absolute path does not.
    """
    from mrscore.resources import DATABASE_PREFIX
    from mrscore.spec.hashing import ground_truth_files

    ref = _ground_truth_ref(setup)
    if ref.startswith(DATABASE_PREFIX) or Path(ref).is_absolute():
        return setup
    role = "file" if isinstance(setup.environment.ground_truth, GeometryGroundTruth) else "yaml"
    path = ground_truth_files(setup)[role].resolve()
    database = data_dir("reference_setups").resolve()
    base = setup.base_dir.resolve() if setup.base_dir is not None else None
    if base is not None and base.parent == database and path.is_relative_to(database):
        # The family's folder, then the path as the family's setup file wrote it (possibly
        # into another family, ../paper2015/...): the setup hash takes it back to that path.
        new = f"{DATABASE_PREFIX}{base.name}/{PurePosixPath(ref).as_posix()}"
    elif path.is_relative_to(database):
        new = DATABASE_PREFIX + path.relative_to(database).as_posix()
    else:
        new = str(path)
    return _with_ground_truth_ref(setup, new)


def copy_setup(setup: Setup, folder: Path, *, setup_id: str | None = None) -> Path:
    """Write ``setup`` into ``folder`` as an editable setup file with its terrain files, the
    way to start a variant of a reference setup; returns the setup file written.

    The setup file is ``folder/<name>.yaml`` (the last part of the id; ``<name>.setup.yaml``
    when the terrain has that name), every field written out. The terrain keeps its path
    when that path stays inside ``folder`` (so a copy that is not edited has the reference's
    content hash), else it goes to ``folder/terrains/``. A map_server terrain takes its image
    along. ``setup_id`` gives the copy a new id. Nothing
    is overwritten: a file that exists already is an error, before anything is written.

    Raises:
        MrscoreError: ``setup_id`` is not a valid id, a file to write exists already, the
            folder cannot be written, or a terrain file cannot be read.
    """
    import yaml

    from mrscore._atomic import atomic_write_bytes, unwritable_reason
    from mrscore.resources import DATABASE_PREFIX
    from mrscore.spec.hashing import ground_truth_files, map_image_path
    from mrscore.spec.loader import dump_yaml, parse_document

    folder = Path(folder)
    if setup_id is not None:
        data = setup.model_dump(mode="json")
        data["id"] = setup_id
        renamed = parse_document(data, "--id")
        assert isinstance(renamed, Setup)
        setup = renamed.with_base_dir(setup.base_dir)
    ref = _ground_truth_ref(setup)
    rel = Path(ref[len(DATABASE_PREFIX) :] if ref.startswith(DATABASE_PREFIX) else ref)
    inside = not ref.startswith(DATABASE_PREFIX) and not rel.is_absolute() and ".." not in rel.parts
    target_rel = rel if inside else Path("terrains") / rel.name
    sources = ground_truth_files(setup)
    writes: dict[Path, bytes] = {}
    is_map = "yaml" in sources
    main = sources["yaml" if is_map else "file"]
    try:
        main_bytes = main.read_bytes()
        writes[folder / target_rel] = main_bytes
        if is_map:
            image = sources.get("image") or map_image_path(main, setup.id)
            image_ref = Path(str(yaml.safe_load(main_bytes).get("image", "")))
            if image_ref.is_absolute() or ".." in image_ref.parts:
                doc = yaml.safe_load(main_bytes)
                doc["image"] = image.name
                writes[folder / target_rel] = yaml.safe_dump(doc, sort_keys=False).encode()
                image_ref = Path(image.name)
            writes[(folder / target_rel).parent / image_ref] = image.read_bytes()
    except OSError as exc:
        raise MrscoreError(
            problem(exc.filename or main, None, None, f"cannot be read ({exc.strerror})")
        ) from None
    copied = (
        setup
        if target_rel == rel and inside
        else _with_ground_truth_ref(setup, target_rel.as_posix())
    )
    setup_file = folder / f"{setup.id.rsplit('/', 1)[-1]}.yaml"
    if setup_file in writes:  # the terrain has that name already
        setup_file = setup_file.with_suffix(".setup.yaml")
    writes = {setup_file: dump_yaml(copied).encode("utf-8"), **writes}
    taken = [p for p in writes if p.exists()]
    if taken:
        raise MrscoreError(
            problem(
                taken[0],
                None,
                None,
                "exists already and is never overwritten",
                "copy into a new folder, or remove the file first",
            )
        )
    reason = unwritable_reason(folder)
    if reason is not None:
        raise MrscoreError(problem(folder, None, None, reason, "give a folder you may write to"))
    done: list[Path] = []
    try:
        for path, data_bytes in writes.items():
            atomic_write_bytes(path, data_bytes)
            done.append(path)
    except OSError as exc:
        for path in done:
            path.unlink(missing_ok=True)
        raise MrscoreError(
            problem(exc.filename or folder, None, None, f"cannot be written ({exc.strerror})")
        ) from None
    return setup_file


@functools.cache
def default_registry() -> SetupDatabase:
    """The registry of the shipped reference setups (built once per process)."""
    return SetupDatabase()


def load_setup(ref: str | Path) -> Setup:
    """A setup from a reference id (``paper2015/maze-n4-v1``) or a setup file
    (``mrscore.load_setup``).

    Raises:
        RegistryError: an unknown id (with the closest ids), or a sweep, which stands for many
            setups.
        SpecError: the file is not a valid setup.
    """
    found = default_registry().resolve(str(ref))
    if isinstance(found, list):
        raise RegistryError(
            f"--setup = {str(ref)!r}: is a sweep of {len(found)} setups; a run belongs to one "
            "setup, give its id (see mrscore setups list)"
        )
    return found


__all__ = [
    "RegistryEntry",
    "SetupDatabase",
    "copy_setup",
    "default_registry",
    "load_setup",
    "portable_setup",
    "split_version",
]
