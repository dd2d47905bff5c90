"""The dataset on disk, as one contract between the recorder and every reader (docs/dataset.md).

- :class:`Layout`: where every file of a dataset is, and which folders are episodes;
- :class:`Dataset` and :class:`Episode`: a dataset opened (dataset.json checked, episode
  folders listed) and its episodes, found by any of their names (:meth:`Dataset.episode`);
- :class:`DatasetInfo` and :class:`EpisodeMeta`: dataset.json and meta.json, read with their
  schema version checked (:func:`read_info`, :func:`read_meta`) and written with :func:`dump`;
- :class:`DatasetError`: the one error of a dataset, naming the file and the field;
- :mod:`vrdemo.dataset.vocabulary`: the namespaces, classes and properties of the event graphs;
- :mod:`vrdemo.dataset.atomic`: writing into a temporary and renaming it into place.

It imports nothing of vrdemo's other packages (docs/architecture.md).
"""

from vrdemo.dataset.episodes import Dataset, Episode
from vrdemo.dataset.errors import DatasetError, EpisodeNameError
from vrdemo.dataset.layout import EPISODE_FILES, Layout
from vrdemo.dataset.models import (
    SCHEMA_VERSION,
    DatasetInfo,
    Demonstrator,
    Disc,
    EpisodeMeta,
    Rectangle,
    Surface,
    dump,
    read_info,
    read_meta,
    world_digest,
)

__all__ = [
    "EPISODE_FILES",
    "SCHEMA_VERSION",
    "Dataset",
    "DatasetError",
    "DatasetInfo",
    "Demonstrator",
    "Disc",
    "Episode",
    "EpisodeMeta",
    "EpisodeNameError",
    "Layout",
    "Rectangle",
    "Surface",
    "dump",
    "read_info",
    "read_meta",
    "world_digest",
]
