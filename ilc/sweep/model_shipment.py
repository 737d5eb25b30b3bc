"""A user's model sent to every Dask worker of a sweep, once, from the client's workspace.

A sweep's settings name their model (``settings["model"]``); if that is a model file
(``FILE.py[:NAME]`` or a name on ``$ILC_MODEL_PATH``), the workers may have neither the file
nor SymPy. :func:`ship` packs the client's built workspace (:func:`generated._shipping.pack`)
into a worker plugin that the scheduler gives every worker, those running and those that join
later; each installs it into its own cache under the same key, so ``generated.get(spec)``
there loads it and compiles its C with the worker's compiler. Shipped models are not sent.
"""

from __future__ import annotations

from distributed.diagnostics.plugin import WorkerPlugin

from generated import _shipping


class ModelShipment(WorkerPlugin):
    """Install a packed model workspace on each worker it is attached to.

    Parameters
    ----------
    shipment : dict
        What :func:`generated._shipping.pack` returned on the client.
    """

    def __init__(self, shipment: dict):
        self.shipment = shipment
        self.name = f"ilc-model-{shipment['key'][:24]}"

    def setup(self, worker=None) -> None:
        """Publish the workspace into this worker's cache and let its spec name it."""
        _shipping.install(self.shipment)


def ship(client, settings: dict) -> str | None:
    """Register the model file that ``settings["model"]`` names with ``client``'s workers.

    Returns
    -------
    str or None
        The plugin's name, or ``None`` when there is nothing to ship (no ``model`` setting,
        or a shipped model).
    """
    spec = settings.get("model") if isinstance(settings, dict) else None
    shipment = _shipping.pack(spec)
    if shipment is None:
        return None
    plugin = ModelShipment(shipment)
    client.register_plugin(plugin, name=plugin.name)
    return plugin.name
