"""HLoc's BaseModel contract as its matchers rely on it: conf merged over default_conf, _init(conf),
forward(data) checks required_inputs and calls _forward(data); dynamic_load imports
`<root>.<name>` and takes its one BaseModel subclass defined in that module."""
import inspect

import torch


class BaseModel(torch.nn.Module):
    default_conf = {}
    required_inputs = []

    def __init__(self, conf):
        super().__init__()
        self.conf = conf = {**self.default_conf, **conf}
        self.required_inputs = list(self.required_inputs)
        self._init(conf)

    def forward(self, data):
        for key in self.required_inputs:
            assert key in data, f"missing key {key} in data"
        return self._forward(data)

    def _init(self, conf):
        raise NotImplementedError

    def _forward(self, data):
        raise NotImplementedError


def dynamic_load(root, model):
    module_path = f"{root.__name__}.{model}"
    module = __import__(module_path, fromlist=[""])
    classes = [c for _, c in inspect.getmembers(module, inspect.isclass) if c.__module__ == module_path]
    classes = [c for c in classes if issubclass(c, BaseModel)]
    assert len(classes) == 1, classes
    return classes[0]
