"""The studio over data/sample as the tests reach it: where things are, and a plain HTTP
client (imported by this folder's tests and its conftest)."""

from __future__ import annotations

import json
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any

REPO = Path(__file__).resolve().parents[2]
SAMPLE = REPO / "data" / "sample"
RULES = REPO / "rules"


class Client:
    """Plain HTTP against a served studio (the status, the body)."""

    def __init__(self, url: str) -> None:
        self.url = url.rstrip("/")

    def get(self, path: str) -> tuple[int, bytes]:
        return self.send(urllib.request.Request(self.url + path))

    def post(self, path: str, body: dict[str, Any]) -> tuple[int, Any]:
        request = urllib.request.Request(
            self.url + path,
            data=json.dumps(body).encode(),
            headers={"Content-Type": "application/json"},
        )
        status, data = self.send(request)
        return status, json.loads(data)

    def json(self, path: str) -> Any:
        status, data = self.get(path)
        assert status == 200, (path, status, data[:300])
        return json.loads(data)

    @staticmethod
    def send(request: urllib.request.Request) -> tuple[int, bytes]:
        try:
            with urllib.request.urlopen(request, timeout=120) as response:
                return response.status, response.read()
        except urllib.error.HTTPError as error:
            return error.code, error.read()
