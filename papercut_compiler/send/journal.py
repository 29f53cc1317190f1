"""The send journal: which commands of a job are known to be done, kept beside the job file.

Written atomically after every block, so an unplugged cable, a stall or Ctrl-C leaves a journal
that `papercut send --resume` can trust.
"""

from __future__ import annotations

import hashlib
import json
import os
from dataclasses import asdict, dataclass
from pathlib import Path


@dataclass
class Journal:
    job: str
    sha256: str
    commands: int
    done: int = 0  # the first command not known to be done
    sent: int = 0  # the first command not yet handed to the port
    flow: str = "xonxoff"
    finished: bool = False

    @staticmethod
    def path_for(job_path: Path) -> Path:
        return job_path.with_name(job_path.name + ".journal.json")

    @classmethod
    def fresh(cls, job_path: Path, data: bytes, commands: int, flow: str) -> Journal:
        return cls(str(job_path), hashlib.sha256(data).hexdigest(), commands, flow=flow)

    @classmethod
    def load(cls, job_path: Path) -> Journal | None:
        """The journal beside `job_path`, None when there is none; ValueError saying why when
        the file is not a journal (edited, or of another kind)."""
        path = cls.path_for(job_path)
        if not path.exists():
            return None
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except OSError as exc:
            raise ValueError(exc.strerror or str(exc)) from None
        except (UnicodeDecodeError, json.JSONDecodeError):
            raise ValueError("not JSON") from None
        if not isinstance(data, dict) or not {"job", "sha256", "commands"} <= set(data) <= set(_TYPES):
            raise ValueError("not a journal's fields")
        for name, value in data.items():
            kind = _TYPES[name]
            if not isinstance(value, kind) or (kind is int and (isinstance(value, bool) or value < 0)):
                raise ValueError(f"its {name} has the wrong type")
        return cls(**data)

    def save(self, job_path: Path) -> None:
        import tempfile

        path = self.path_for(job_path)
        # a new temporary (O_EXCL: a symlink planted at a fixed name is never written through)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "w", encoding="utf-8") as fh:
                fh.write(json.dumps(asdict(self), indent=1, sort_keys=True) + "\n")
            os.replace(tmp, path)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise


_TYPES = {"job": str, "sha256": str, "commands": int, "done": int, "sent": int, "flow": str, "finished": bool}
"""The type of each field of a journal file (a count is a non-negative int)."""
