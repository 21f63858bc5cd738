# schema/: numbered SQL migrations and the OpenAPI document, embedded into the binary by server/.
