"""The design space of a study as arrays: propulsor options (group rows) and battery packs.

A study's catalogue is either

* a **group sheet** (seed 002 §V, Table 1): each row is a motor, a propeller, a battery and an
  ESC used together; a design picks one row per propulsor group (seed 002 eq. (4)); or
* **part catalogues** (``[catalogue] motors, propellers, escs, batteries``): a propulsor option is
  one motor x propeller x ESC combination, and a design picks one option per propulsor group and
  one battery pack for the whole vehicle -- the way a designer shops.

:class:`GroupTable` holds one array element per propulsor option, :class:`BatteryTable` one per
pack, both in SI and built once from the component objects of :mod:`nrotor.model.components`
(the eq. (8) propeller at the study's air density or the row's static coefficients, the eq. (10)
motor, ESC, battery), so that the vectorised screening and the per-design path use the same
numbers.  Part names travel with the arrays (``*_name``), so that results name motors,
propellers, ESCs and batteries, not row numbers.

Examples
--------
>>> from nrotor.design.catalog import default_groups
>>> g = GroupTable.from_frame(default_groups().iloc[:3], 1.225)
>>> len(g), g.parts(0)[0]["kind"]
(3, 'motor')
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..io.errors import InputError
from ..model.components import Propulsor
from .catalog import (battery_from_row, default_groups, esc_from_row, group_components, load_catalog,
                      motor_from_row, propeller_from_row, read_catalog)

__all__ = ["GroupTable", "BatteryTable", "bundled_parts", "BUNDLED_PARTS", "load_parts"]

#: the shipped real-parts catalogue (``nrotor/data/parts/*.csv``, docs/parts_catalogue.md)
BUNDLED_PARTS = {"motors": "motors.csv", "propellers": "propellers.csv", "escs": "escs.csv",
                 "batteries": "batteries.csv"}


def bundled_parts(kind: str) -> pd.DataFrame:
    """The shipped catalogue of real ``kind`` (``motors``, ``propellers``, ``escs``, ``batteries``), SI."""
    name = BUNDLED_PARTS[kind]
    ref = resources.files("nrotor").joinpath("data", "parts", name)
    with ref.open("r", encoding="utf-8") as fh:
        return read_catalog(fh, kind, file=f"nrotor/data/parts/{name}")


def load_parts(kind: str, path: str) -> pd.DataFrame:
    """A part catalogue: ``"bundled"`` or a CSV path (nrotor's schema, :mod:`.catalog`)."""
    return bundled_parts(kind) if path == "bundled" else load_catalog(path, kind)


def _table_propeller(row, base):
    """A measured-table propeller (UIUC static or APC PER3) from a ``propellers`` row's ``data_file``.

    The file is found as given (absolute), else in ``base`` (the study's ``propeller_data`` folder, or
    the propellers catalogue's own folder).  Diameter, pitch, blades and mass come from the row."""
    from ..model.components import TablePropeller
    path = propeller_data_path(row, base)
    blades = row.get("blades")
    mass = row.get("mass_kg")
    return TablePropeller.from_file(path, diameter_m=float(row["diameter_m"]), pitch_m=float(row["pitch_m"]),
                                    blades=int(blades) if blades == blades and blades is not None else 2,
                                    mass_kg=float(mass) if mass == mass and mass is not None else None)


def _has_data_file(row) -> bool:
    v = row.get("data_file")
    return isinstance(v, str) and bool(v.strip())


def propeller_data_path(row, base) -> Path:
    """The data file of a ``propellers`` row: as given if absolute, else in ``base``."""
    name = row.get("data_file")
    if not isinstance(name, str) or not name.strip():
        raise InputError("propeller_model = \"table\" needs the row's data_file (a UIUC static or APC PER3 file)",
                         field=f"id {row.get('id')}, column data_file")
    path = Path(name.strip())
    if not path.is_absolute():
        if base is None:
            raise InputError("data_file is relative: give [catalogue] propeller_data = \"FOLDER\"",
                             field=f"id {row.get('id')}, column data_file", value=name)
        path = Path(base) / path
    if not path.is_file():
        raise InputError(f"data file not found ({path})", field=f"id {row.get('id')}, column data_file",
                         value=name)
    return path


def _label(row, kind: str) -> str:
    for k in ("name", "id"):
        v = row.get(k)
        if isinstance(v, str) and v.strip():
            maker = row.get("manufacturer")
            if k == "name" and isinstance(maker, str) and maker.strip() and not v.startswith(maker):
                return f"{maker.strip()} {v.strip()}"
            return v.strip()
    return f"{kind} {row.get('id')}"


#: Battery attributes a BatteryTable holds (one array each)
_PACK_FIELDS = ("voltage_v", "capacity_c", "usable_charge_c", "resistance_ohm", "max_current_a", "mass_kg")


@dataclass
class BatteryTable:
    """Battery packs as arrays (one element per pack; SI)."""

    ids: np.ndarray
    voltage_v: np.ndarray
    capacity_c: np.ndarray
    usable_charge_c: np.ndarray
    resistance_ohm: np.ndarray
    max_current_a: np.ndarray
    mass_kg: np.ndarray
    names: list
    table: Any = None

    def __len__(self) -> int:
        return len(self.ids)

    @property
    def specific_energy_j_per_kg(self) -> np.ndarray:
        """Nominal energy per mass ``U_b Q / m`` (J/kg)."""
        return self.voltage_v * self.capacity_c / self.mass_kg

    @classmethod
    def from_frame(cls, df: pd.DataFrame, prefix: str = "", names=None, ids=None) -> "BatteryTable":
        packs = []
        for _, row in df.iterrows():
            b = battery_from_row(row, prefix=prefix)
            if not b.mass_kg > 0:
                raise InputError("a battery needs its mass (the mass budget counts it)",
                                 field=f"id {row.get('id')}, column {prefix}mass_g")
            packs.append(b)
        arr = {k: np.array([getattr(b, k) for b in packs], dtype=float) for k in _PACK_FIELDS}
        if names is None:
            # a pack is known by its configuration too (catalogues such as FAST-UAV's list one cell type in
            # many series x parallel configurations under one name)
            names = []
            for (_, r), b in zip(df.iterrows(), packs):
                lab = _label(r, "battery")
                if "mah" not in lab.lower():
                    lab += f" ({b.voltage_v:g} V, {b.capacity_c / 3.6:.0f} mAh)"
                names.append(lab)
        if ids is None:
            ids = np.arange(1, len(df) + 1)
        return cls(ids=np.asarray(ids, dtype=np.int64), names=list(names), table=df, **arr)


@dataclass
class GroupTable:
    """Per-option model constants (one array element per propulsor option).

    For a group sheet the battery arrays (``u_b``, ``battery_*``) are the row's pack; with part
    catalogues ``batteries`` holds the packs and the battery arrays of the options are NaN.
    """

    ids: np.ndarray
    c_t: np.ndarray
    c_m: np.ndarray
    k_e: np.ndarray
    r_m: np.ndarray
    i0: np.ndarray
    inertia: np.ndarray           #: J_i = motor rotor + propeller, kg m^2
    u_b: np.ndarray
    radius_m: np.ndarray
    motor_max_current_a: np.ndarray
    esc_r: np.ndarray
    propulsor_mass_kg: np.ndarray  #: motor + propeller + ESC, kg
    battery_charge_c: np.ndarray   #: usable charge, C
    battery_r: np.ndarray
    battery_mass_kg: np.ndarray
    battery_max_current_a: np.ndarray
    kv_rpm_per_v: np.ndarray
    diameter_in: np.ndarray
    pitch_in: np.ndarray
    rho: float
    esc_max_current_a: np.ndarray = None
    battery_capacity_c: np.ndarray = None
    motor_mass_kg: np.ndarray = None
    prop_mass_kg: np.ndarray = None
    esc_mass_kg: np.ndarray = None
    blades: np.ndarray = None
    motor_names: list = field(default_factory=list)
    prop_names: list = field(default_factory=list)
    esc_names: list = field(default_factory=list)
    battery_names: list = field(default_factory=list)
    batteries: BatteryTable | None = None
    table: Any = None             #: the SI DataFrame (group sheet) or the part tables (dict)
    prop_index: np.ndarray = None  #: propeller row of each option (part catalogues)
    prop_models: list = None      #: the propellers, when their coefficients depend on the speed (tables)

    @property
    def speed_dependent(self) -> bool:
        """Whether the propellers' C_T, C_P depend on the speed (measured tables)."""
        return self.prop_models is not None

    def coefficients_at(self, rows: np.ndarray, omega: np.ndarray):
        """``c_T, c_M`` of the options ``rows`` at the speeds ``omega`` (same shape), from each
        propeller's table (:meth:`nrotor.model.components.Propeller.coefficients`)."""
        pi = self.prop_index[rows]
        ct = np.empty(np.shape(omega))
        cm = np.empty(np.shape(omega))
        for k in np.unique(pi):
            sel = pi == k
            ct[sel], cm[sel] = self.prop_models[int(k)].coefficients(np.asarray(omega)[sel], self.rho)
        return ct, cm

    def __len__(self) -> int:
        return len(self.ids)

    @classmethod
    def from_frame(cls, df, rho: float, propeller_model: str = "eq8") -> "GroupTable":
        """From a ``groups`` sheet (SI DataFrame of :func:`~.catalog.load_catalog`)."""
        cols: dict[str, list] = {k: [] for k in (
            "c_t", "c_m", "k_e", "r_m", "i0", "inertia", "u_b", "radius_m", "motor_max_current_a",
            "esc_r", "propulsor_mass_kg", "esc_max_current_a", "motor_mass_kg", "prop_mass_kg", "esc_mass_kg",
            "blades")}
        names: dict[str, list] = {"motor": [], "prop": [], "esc": [], "battery": []}
        for _, row in df.iterrows():
            c = group_components(row, model=propeller_model)
            prop, mot, esc, bat = c["propeller"], c["motor"], c["esc"], c["battery"]
            ct, cm = prop.coefficients(0.0, rho)
            p = Propulsor(prop, mot, esc, battery_voltage_v=c["battery_voltage_v"])
            gid = int(row["id"])
            cols["c_t"].append(float(ct))
            cols["c_m"].append(float(cm))
            cols["k_e"].append(mot.k_e)
            cols["r_m"].append(mot.resistance_ohm)
            cols["i0"].append(mot.no_load_current_a)
            cols["inertia"].append(p.inertia_kg_m2)
            cols["u_b"].append(c["battery_voltage_v"])
            cols["radius_m"].append(prop.diameter_m / 2.0)
            cols["motor_max_current_a"].append(mot.max_current_a)
            cols["esc_r"].append(esc.resistance_ohm)
            cols["propulsor_mass_kg"].append(mot.mass_kg + prop.mass_kg + esc.mass_kg)
            cols["esc_max_current_a"].append(esc.max_current_a)
            cols["motor_mass_kg"].append(mot.mass_kg)
            cols["prop_mass_kg"].append(prop.mass_kg)
            cols["esc_mass_kg"].append(esc.mass_kg)
            cols["blades"].append(prop.blades)
            names["motor"].append(f"group {gid} motor: K_V {mot.kv_rpm_per_v:.0f} rpm/V, "
                                  f"{mot.mass_kg * 1e3:.0f} g, R {mot.resistance_ohm * 1e3:.0f} mohm")
            names["prop"].append(f"group {gid} propeller: {prop.diameter_m / 0.0254:g} x "
                                 f"{prop.pitch_m / 0.0254:g} in, {prop.blades} blades")
            names["esc"].append(f"group {gid} ESC: {esc.max_current_a:g} A")
            names["battery"].append(f"group {gid} battery: {c['battery_voltage_v']:g} V, "
                                    f"{bat.capacity_c / 3.6:.0f} mAh, {bat.mass_kg * 1e3:.0f} g")
        arr = {k: np.array(v, dtype=float) for k, v in cols.items()}
        packs = BatteryTable.from_frame(df, prefix="battery_", names=names["battery"], ids=df["id"])
        arr.update(battery_charge_c=packs.usable_charge_c, battery_r=packs.resistance_ohm,
                   battery_mass_kg=packs.mass_kg, battery_max_current_a=packs.max_current_a,
                   battery_capacity_c=packs.capacity_c)
        return cls(ids=df["id"].to_numpy(dtype=np.int64), rho=float(rho),
                   kv_rpm_per_v=df["kv_rad_per_s_per_v"].to_numpy(dtype=float) * 30.0 / math.pi,
                   diameter_in=df["prop_diameter_m"].to_numpy(dtype=float) / 0.0254,
                   pitch_in=df["prop_pitch_m"].to_numpy(dtype=float) / 0.0254, table=df,
                   motor_names=names["motor"], prop_names=names["prop"], esc_names=names["esc"],
                   battery_names=names["battery"], **arr)

    @classmethod
    def from_parts(cls, motors: pd.DataFrame, propellers: pd.DataFrame, escs: pd.DataFrame,
                   batteries: pd.DataFrame, rho: float, propeller_model: str = "eq8",
                   sources: dict | None = None, data_dir: str | None = None) -> "GroupTable":
        """Every motor x propeller x ESC as an option (motor-major), and the packs of ``batteries``.

        The component models are built once per catalogue row and combined by indexing, so a
        catalogue of 20 x 20 x 16 options costs 56 model builds, not 6,400.
        """
        for kind, df in (("motors", motors), ("propellers", propellers), ("escs", escs),
                         ("batteries", batteries)):
            if len(df) == 0:
                raise InputError(f"the {kind} catalogue has no rows", field=f"catalogue.{kind}")
        sources = sources or {}

        def build(kind, df, make):
            out = []
            for i, (_, r) in enumerate(df.iterrows()):
                try:
                    out.append(make(r))
                except InputError as err:       # name the catalogue file and its data row
                    extra = {"value": err.value} if err.has_value else {}
                    raise InputError(err.rule, file=err.file or sources.get(kind, f"<{kind} catalogue>"),
                                     field=f"row {i + 1} ({err.field})", **extra) from None
            return out

        mots = build("motors", motors, motor_from_row)
        if propeller_model == "table":
            base = Path(data_dir) if data_dir else (Path(sources["propellers"]).parent if sources.get(
                "propellers") not in (None, "bundled") else None)
            # the measured table where the row has one, else the row's static coefficients
            props = build("propellers", propellers, lambda r: _table_propeller(r, base) if _has_data_file(r)
                          else propeller_from_row(r, model="static", rho=rho))
        else:
            props = build("propellers", propellers,
                          lambda r: propeller_from_row(r, model=propeller_model, rho=rho))
        escs_m = build("escs", escs, esc_from_row)
        for (_, r), e in zip(escs.iterrows(), escs_m):
            if not e.mass_kg > 0:
                raise InputError("an ESC needs its mass (the mass budget counts it)",
                                 field=f"id {r.get('id')}, column mass_g")
        for (_, r), p in zip(propellers.iterrows(), props):
            if not (np.isfinite(p.mass_kg) and p.mass_kg > 0):
                raise InputError("a propeller needs its mass", field=f"id {r.get('id')}, column mass_g")
        nm, npp, ne = len(mots), len(props), len(escs_m)
        im, ip, ie = (g.ravel() for g in np.meshgrid(np.arange(nm), np.arange(npp), np.arange(ne),
                                                     indexing="ij"))
        ctm = np.array([[float(np.asarray(x)) for x in p.coefficients(0.0, rho)] for p in props])
        m_arr = {k: np.array([getattr(m, k) for m in mots], dtype=float)
                 for k in ("k_e", "resistance_ohm", "no_load_current_a", "max_current_a", "mass_kg")}
        # J_i = motor rotor + propeller (the Propulsor's own sum), per motor x propeller pair
        jmp = np.array([[Propulsor(p, m, escs_m[0], battery_voltage_v=10.0).inertia_kg_m2 for p in props]
                        for m in mots])
        e_arr = {k: np.array([getattr(e, k) for e in escs_m], dtype=float)
                 for k in ("resistance_ohm", "max_current_a", "mass_kg")}
        p_mass = np.array([p.mass_kg for p in props], dtype=float)
        nan = np.full(len(im), np.nan)
        bt = BatteryTable.from_frame(batteries)
        mnames = [_label(r, "motor") for _, r in motors.iterrows()]
        pnames = [_label(r, "propeller") for _, r in propellers.iterrows()]
        enames = [_label(r, "ESC") for _, r in escs.iterrows()]
        return cls(
            ids=np.arange(1, len(im) + 1, dtype=np.int64), rho=float(rho),
            c_t=ctm[ip, 0], c_m=ctm[ip, 1], k_e=m_arr["k_e"][im], r_m=m_arr["resistance_ohm"][im],
            i0=m_arr["no_load_current_a"][im], inertia=jmp[im, ip], u_b=nan.copy(),
            radius_m=np.array([p.diameter_m / 2 for p in props])[ip],
            motor_max_current_a=m_arr["max_current_a"][im], esc_r=e_arr["resistance_ohm"][ie],
            propulsor_mass_kg=m_arr["mass_kg"][im] + p_mass[ip] + e_arr["mass_kg"][ie],
            battery_charge_c=nan.copy(), battery_r=nan.copy(), battery_mass_kg=nan.copy(),
            battery_max_current_a=nan.copy(),
            kv_rpm_per_v=np.array([m.kv_rpm_per_v for m in mots])[im],
            diameter_in=np.array([p.diameter_m / 0.0254 for p in props])[ip],
            pitch_in=np.array([p.pitch_m / 0.0254 for p in props])[ip],
            esc_max_current_a=e_arr["max_current_a"][ie], battery_capacity_c=nan.copy(),
            motor_mass_kg=m_arr["mass_kg"][im], prop_mass_kg=p_mass[ip], esc_mass_kg=e_arr["mass_kg"][ie],
            blades=np.array([p.blades for p in props], dtype=float)[ip],
            motor_names=[mnames[i] for i in im], prop_names=[pnames[i] for i in ip],
            esc_names=[enames[i] for i in ie], battery_names=[], batteries=bt,
            table={"motors": motors, "propellers": propellers, "escs": escs, "batteries": batteries,
                   "index": np.stack([im, ip, ie], axis=1)},
            prop_index=ip, prop_models=props if propeller_model == "table" else None)

    @classmethod
    def for_study(cls, study) -> "GroupTable":
        if study.uses_parts:
            paths = study.parts_paths()
            tabs = [load_parts(k, p) for k, p in zip(("motors", "propellers", "escs", "batteries"), paths)]
            return cls.from_parts(*tabs, rho=study.air_density_kg_per_m3, propeller_model=study.propeller_model,
                                  sources=dict(zip(("motors", "propellers", "escs", "batteries"), paths)),
                                  data_dir=study.propeller_data)
        path = study.catalogue_path()
        df = default_groups() if path == "default" else load_catalog(path, "groups")
        return cls.from_frame(df, study.air_density_kg_per_m3, propeller_model=study.propeller_model)

    def fingerprint_text(self) -> str:
        """Text that identifies the catalogue (hashed into the results-store key)."""
        if isinstance(self.table, dict):
            return "".join(self.table[k].to_csv(index=False) for k in ("motors", "propellers", "escs",
                                                                       "batteries"))
        return self.table.to_csv(index=False)

    def index(self, ids, field: str = "catalogue.ids", file: str | None = None) -> np.ndarray:
        """Row indices of catalogue IDs (InputError for an unknown ID)."""
        pos = {int(v): i for i, v in enumerate(self.ids)}
        out = []
        for v in np.atleast_1d(ids):
            if int(v) not in pos:
                raise InputError(f"no group with this ID in the catalogue ({len(self.ids)} rows, IDs "
                                 f"{int(self.ids.min())}..{int(self.ids.max())})", file=file, field=field,
                                 value=int(v))
            out.append(pos[int(v)])
        return np.array(out, dtype=np.int64)

    def row(self, gid: int):
        return self.table.iloc[int(self.index([gid])[0])]

    def parts(self, row: int, battery_row: int | None = None) -> list:
        """The named parts of option ``row`` (and of pack ``battery_row``): a list of dicts."""
        out = [{"kind": "motor", "name": self.motor_names[row]},
               {"kind": "propeller", "name": self.prop_names[row]},
               {"kind": "esc", "name": self.esc_names[row]}]
        if self.batteries is not None and battery_row is not None:
            out.append({"kind": "battery", "name": self.batteries.names[battery_row]})
        elif self.batteries is None:
            out.append({"kind": "battery", "name": self.battery_names[row]})
        return out
